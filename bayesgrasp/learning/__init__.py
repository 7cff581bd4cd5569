"""The learning stack: VPT reader, GRE windows, SCG patches, networks and their training.

It needs PyTorch, torchvision and OpenCV, which come with the ``learn`` extra
(``pip install 'bayesgrasp[learn]'``); the simulator, the metric and the dataset factory do not.
"""

import importlib.util as _util

from bayesgrasp.core.errors import MissingExtraError as _MissingExtraError

_MISSING = [m for m in ("torch", "torchvision", "cv2") if _util.find_spec(m) is None]
if _MISSING:
    raise _MissingExtraError(
        f"bayesgrasp.learning needs {', '.join(_MISSING)}, which come with the learning extra: "
        "pip install 'bayesgrasp[learn]'"
    )
