"""asammdf imported only by what writes or reads MF4, not by every `import can`.

python-can's `can.io.mf4` imports asammdf, and asammdf pandas, in `import can` wherever asammdf is
installed (the mdf and test extras): 0.7 s and 60 MB more per `abs-hil` process on a host, 2.3 s
in the UML guest, where each system call traps. Only `can.log_formats: [.., mf4]` and
`abs-hil export --mf4` use it. The command line defers it (`defer`) before its first `import can`;
those two take it back (`restore`) when they need it.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys

NAME = "asammdf"


class DeferredImport(importlib.abc.MetaPathFinder):
    """On sys.meta_path: `import asammdf` fails as if it were not installed (python-can then leaves
    MF4 out), until `restore` takes it off."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname == NAME or fullname.startswith(NAME + "."):
            raise ModuleNotFoundError(f"{NAME} deferred (abs_hil.lazy_asammdf)", name=fullname)
        return None


def defer() -> None:
    """Before the process's first `import can`; a no-op once asammdf is imported."""
    if NAME not in sys.modules and not deferred():
        sys.meta_path.insert(0, DeferredImport())


def deferred() -> bool:
    return any(isinstance(f, DeferredImport) for f in sys.meta_path)


def restore() -> None:
    """Undo `defer`: asammdf importable, and python-can's mf4 module run again in its own namespace,
    so that the MF4Writer and MF4Reader classes that can.Logger and can.LogReader hold find it."""
    if not deferred():
        return
    sys.meta_path[:] = [f for f in sys.meta_path if not isinstance(f, DeferredImport)]
    mf4 = sys.modules.get("can.io.mf4")
    if mf4 is not None:
        importlib.reload(mf4)


def installed() -> bool:
    """Whether asammdf can be imported (deferred or not), without importing it."""
    if NAME in sys.modules:
        return sys.modules[NAME] is not None      # None: made unimportable on purpose
    return importlib.machinery.PathFinder.find_spec(NAME) is not None
