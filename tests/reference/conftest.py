"""Make the NumPy reference importable as ``reference`` without the compiled extension.

``python/onlineq/__init__.py`` imports the Rust extension, so the reference package (which imports
only numpy and itself) is put on the path directly: ``import reference``.
"""

import sys
from pathlib import Path

_ONLINEQ_DIR = Path(__file__).resolve().parents[2] / "python" / "onlineq"
if str(_ONLINEQ_DIR) not in sys.path:
    sys.path.insert(0, str(_ONLINEQ_DIR))
