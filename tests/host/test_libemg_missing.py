"""Without LibEMG (the main venv: LibEMG pins numpy<2), the LibEMG bridge says in one line what to install."""

import importlib.util

import pytest

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.recording.libemg import offline_data_handler, telefmg_streamer

pytestmark = pytest.mark.skipif(importlib.util.find_spec("libemg") is not None, reason="LibEMG is installed here")


@pytest.mark.parametrize("call", [lambda: telefmg_streamer("sim://"), lambda: offline_data_handler("any.h5")])
def test_a_missing_libemg_is_one_line_naming_the_extra(call):
    with pytest.raises(TeleFMGError) as e:
        call()
    assert e.value.code == ErrorCode.MISSING_EXTRA
    assert str(e.value) == "E91 missing_extra: LibEMG is not installed: pip install 'telefmg[libemg]'"
