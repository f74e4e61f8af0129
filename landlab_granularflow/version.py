"""The package's version, from the metadata of its installation."""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version

try:
    __version__ = version("landlab-granularflow")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"
