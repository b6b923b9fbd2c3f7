"""Where frames go: the HDF5 recording format and its writer (writer, docs/RECORDING.md), its reader
(reader), a band and glove recorded together with the glove's angles aligned to the frames (recorder),
and a Lab Streaming Layer outlet (lsl, optional: pylsl)."""

from .reader import list_sessions, load_session, open_recording, session_summary
from .recorder import record_session
from .writer import FORMAT, FORMAT_VERSION, RecordingWriter

__all__ = [
    "RecordingWriter",
    "FORMAT",
    "FORMAT_VERSION",
    "open_recording",
    "list_sessions",
    "load_session",
    "session_summary",
    "record_session",
]
