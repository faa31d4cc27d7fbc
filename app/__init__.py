"""dapf: the `dapf` command and the browser visualiser (a viser server) over dapf_core.

The planning library is `dapf_core`; this package is its shell: `dapf.cli` (the command,
also `python -m dapf`), `dapf.server` (the app) and `dapf.screenshot` (headless renders).
"""

from dapf_core import __version__

__all__ = ["__version__"]
