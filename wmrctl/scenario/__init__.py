"""Config files: their schema, reader and error messages."""
# every kind of config file in strict.FILE_KINDS before one is read, in the order a document is
# recognised (a search file by its kind, then a sweep, then a compare file)
from . import search, sweep, compare  # noqa: F401, I001
