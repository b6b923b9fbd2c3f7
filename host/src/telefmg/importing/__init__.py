"""`telefmg import`: other tools' FMG data (CSV, .npy, .npz) as TeleFMG recordings (docs/RECORDING.md,
"Imported sessions"): tables read (table), what to read from them (spec, presets), their rows marked
as sessions and users on a checked clock (pieces), the sessions built with every trap reported
(assemble), and written (write)."""

from .assemble import Finding, Imported, ImportedSession, import_tables
from .presets import PRESETS, Preset, preset
from .spec import ImportSpec
from .write import write_imported

__all__ = [
    "ImportSpec",
    "import_tables",
    "Imported",
    "ImportedSession",
    "Finding",
    "PRESETS",
    "Preset",
    "preset",
    "write_imported",
]
