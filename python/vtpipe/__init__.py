"""vtpipe: Python access to vtpipe recordings (.vtlog), pure Python (numpy, pandas and
python3-protobuf from Debian). See docs/python.md.

    import vtpipe
    log = vtpipe.Log("runs/seed_grasp_vision_touch.vtlog")
    df = log.to_frame("left_slip.contacts")

    with vtpipe.connect("ws://127.0.0.1:8765") as live:   # a running graph's live view
        for topic, log_time_ns, message in live: ...
"""

from ._log import Damage, Log, LogError, Record, Stream
from .live import ConnectError, LiveClient, StatusWarning, connect

__all__ = ["Log", "LogError", "Damage", "Record", "Stream", "connect", "LiveClient",
           "ConnectError", "StatusWarning"]
__version__ = "0.1"
