"""A numba cache key that covers every module of the package's kernels.

Numba keys a cached kernel on the source of the one file that defines it.
A kernel that inlines a helper from another module (the sweep and
``region.segment_bounds``, the Savage-Hutter kernel and ``_tanh.tanh``)
would therefore keep its stale machine code after an edit of the helper
(numba issues 1833 and 8359). The locators below key every kernel of the
package on the sources of all the modules that define kernels instead, so
that an edit of any of them recompiles the package's kernels on their next
use. Importing the module installs them (the package imports it first).
They are numba's own locators (a cache directory given by
``NUMBA_CACHE_DIR``, else ``__pycache__``) with that one change.
"""

import hashlib
from pathlib import Path

from numba.core import caching

PACKAGE = Path(__file__).resolve().parent
#: The modules that define numba kernels, relative to the package.
KERNEL_MODULES = ("solver/*.py", "rheology/*.py", "field_sync.py")


def kernel_sources():
    """Paths of the modules that define kernels, sorted.

    Examples
    --------
    >>> names = [path.relative_to(PACKAGE).as_posix() for path in kernel_sources()]
    >>> names[0], "solver/_kernels.py" in names, "solver/erosion.py" in names
    ('field_sync.py', True, True)
    """
    return sorted(path for pattern in KERNEL_MODULES for path in PACKAGE.glob(pattern))


def sources_stamp():
    """SHA-256 digest of the names and contents of :func:`kernel_sources`."""
    digest = hashlib.sha256()
    for path in kernel_sources():
        digest.update(path.relative_to(PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.digest()


class _PackageStamp:
    """Locator mixin: the package's kernels are stamped with :func:`sources_stamp`."""

    def get_source_stamp(self):
        return sources_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not Path(py_file).resolve().is_relative_to(PACKAGE):
            return None
        return super().from_function(py_func, py_file)


class PackageCacheDirLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """The cache of ``NUMBA_CACHE_DIR``, for the package's kernels."""


class PackageInTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """The ``__pycache__`` cache beside the source, for the package's kernels."""


def install():
    """Put the package's locators first, so that numba asks them before its own."""
    locators = caching.CacheImpl._locator_classes
    for locator in (PackageInTreeLocator, PackageCacheDirLocator):
        if locator not in locators:
            locators.insert(0, locator)


install()
