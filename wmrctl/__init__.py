"""wmrctl: run, compare and sweep the controllers of Luo, Wu, Liu, Guan (2014),
"Wheeled Mobile Robot RBFNN Dynamic Surface Control Based on Disturbance Observer",
ISRN Applied Mathematics, doi:10.1155/2014/634936.

Importing the package is light: numba, scipy and matplotlib load only when a
simulation or a plot needs them.
"""
__version__ = "0.1.0"
