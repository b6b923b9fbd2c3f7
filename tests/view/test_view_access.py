"""`telefmg view` trusts no caller: a foreign Origin or a missing/wrong token is refused before any state
goes out, every command is validated (names only inside the data folder), and a malformed message gets
a reply while the socket and the band keep running."""

import asyncio
import json

import pytest
from loopback import free_port
from view_process import serve_view, token_of

pytestmark = [pytest.mark.emulator, pytest.mark.slow]


@pytest.fixture(scope="module")
def view(tmp_path_factory):
    data = tmp_path_factory.mktemp("view-data")
    port = free_port()
    p, url = serve_view(["--port", "sim://?seed=1&scenario=relax", "--out", str(data)], port)
    yield port, token_of(url), data
    p.terminate()
    p.wait(timeout=10)
    err = p.stderr.read()
    assert "Traceback" not in err, err


async def _connect(port: int, token: str | None, origin: str | None):
    import aiohttp

    session = aiohttp.ClientSession()
    url = f"http://127.0.0.1:{port}/ws" + ("" if token is None else f"?token={token}")
    headers = {} if origin is None else {"Origin": origin}
    try:
        return session, await session.ws_connect(url, headers=headers)
    except aiohttp.WSServerHandshakeError as e:
        await session.close()
        return None, e.status


def _refused(port, token, origin) -> int:
    async def go():
        session, ws = await _connect(port, token, origin)
        if session is not None:
            await session.close()
        return ws

    return asyncio.run(go())


def test_a_foreign_origin_is_refused_and_gets_no_state(view):
    import urllib.error
    import urllib.request

    port, token, _ = view
    assert _refused(port, token, "http://evil.example") == 403
    assert _refused(port, token, f"http://127.0.0.1:{port + 1}") == 403  # another local page's port
    req = urllib.request.Request(
        f"http://127.0.0.1:{port}/api/state?token={token}", headers={"Origin": "http://evil.example"}
    )
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(req, timeout=5)
    assert e.value.code == 403 and b"frame" not in e.value.read()


def test_without_or_with_a_wrong_token_it_is_refused(view):
    import urllib.error
    import urllib.request

    port, token, _ = view
    own = f"http://127.0.0.1:{port}"
    assert _refused(port, None, own) == 403
    assert _refused(port, token[:-1] + ("A" if token[-1] != "A" else "B"), own) == 403
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(f"{own}/api/state", timeout=5)
    assert e.value.code == 403
    with urllib.request.urlopen(f"{own}/api/state?token={token}", timeout=5) as r:
        assert json.loads(r.read())["grid"] == [4, 7]


async def _session(port: int, token: str, sends: list) -> list[dict]:
    session, ws = await _connect(port, token, f"http://127.0.0.1:{port}")
    replies = []
    try:
        for msg in sends:
            await ws.send_str(msg if isinstance(msg, str) else json.dumps(msg))
            while True:
                got = json.loads((await ws.receive(timeout=20)).data)
                if "reply" in got:
                    replies.append(got["reply"])
                    break
        frames = []
        for _ in range(40):  # the band still streams to this same socket
            got = json.loads((await ws.receive(timeout=5)).data)
            if "state" in got and got["state"]["frame"]:
                frames.append(got["state"]["frame"]["seq"])
        replies.append({"seqs": frames})
    finally:
        await session.close()
    return replies


def test_bad_names_are_refused_and_nothing_is_written(view, tmp_path):
    port, token, data = view
    outside = tmp_path / "written_by_other_site.h5"
    bad = [
        {"action": "record_start", "name": "../x.h5"},
        {"action": "record_start", "name": str(outside)},
        {"action": "record_start", "name": "sub/x.h5"},
        {"action": "record_start", "name": "..h5"},
        {"action": "record_start", "path": str(outside)},  # the old field: not accepted
        {"action": "calibrate", "name": "../me"},
    ]
    replies = asyncio.run(_session(port, token, bad))
    assert all(r["ok"] is False for r in replies[:-1]), replies
    assert "plain file name" in replies[0]["error"] and "not path" in replies[4]["error"]
    assert not outside.exists() and not (data.parent / "x.h5").exists() and list(data.iterdir()) == []


def test_malformed_messages_get_a_reply_and_the_socket_and_band_keep_running(view):
    port, token, _ = view
    sends = [
        "not json{",
        "[1, 2]",
        {"action": "explode"},
        {"action": "start", "rate": "fast"},
        {"action": "start", "rate": True},
        {"action": "start", "rate": 10**6},
        {"action": "record_start", "name": 5},
    ]
    replies = asyncio.run(_session(port, token, sends))
    errors = [r["error"] for r in replies[:-1]]
    assert all(r["ok"] is False for r in replies[:-1])
    assert errors[0].startswith("not JSON") and "JSON object" in errors[1] and "unknown action" in errors[2]
    assert "whole number" in errors[3] and "whole number" in errors[4] and "outside the band's" in errors[5]
    assert "a string" in errors[6]
    seqs = replies[-1]["seqs"]
    assert len(seqs) >= 10 and seqs[-1] > seqs[0]  # the band kept streaming throughout


def test_with_the_right_token_and_origin_the_controls_work(view):
    from telefmg.recording.reader import list_sessions, open_recording

    port, token, data = view
    sends = [
        {"action": "record_start", "name": "ok.h5"},
        {"action": "baseline"},
        {"action": "record_stop"},
        {"action": "stop"},
        {"action": "start", "rate": 40},
    ]
    replies = asyncio.run(_session(port, token, sends))
    assert [r["ok"] for r in replies[:-1]] == [True] * 5, replies
    assert replies[0]["path"] == str(data / "ok.h5") and replies[2]["frames"] > 0
    f = open_recording(data / "ok.h5")
    assert len(list_sessions(f)) == 1
    f.close()


def test_the_hand_meshes_and_recordings_are_served_only_with_the_token_and_only_their_own_files(view):
    import urllib.error
    import urllib.request

    port, token, data = view
    own = f"http://127.0.0.1:{port}"

    def status(path: str) -> int:
        try:
            with urllib.request.urlopen(own + path, timeout=5) as r:
                return r.status
        except urllib.error.HTTPError as e:
            return e.code

    (data / "planted.h5").write_bytes(b"not made by this run")
    assert status(f"/api/hand?token={token}") == 200
    assert status(f"/hand/base_link.stl?token={token}") == 200  # the hand's own mesh
    for path in ("/api/hand", "/hand/base_link.stl", "/recordings/planted.h5"):
        assert status(path) == 403 and status(path + "?token=wrong") == 403
    assert status(f"/hand/right_hand.xml?token={token}") == 404  # a file beside the meshes, not one of them
    assert status(f"/recordings/planted.h5?token={token}") == 404  # in the folder, but not recorded by this run
    assert status(f"/recordings/..%2Fsecret.h5?token={token}") == 404
    assert status("/static/app.js") == 200 and status("/static/vendor/three/build/three.module.js") == 200
    assert status("/static/../server.py") == 404 and status("/static/%2e%2e/server.py") == 404
    with urllib.request.urlopen(f"{own}/api/hand?token={token}", timeout=5) as r:
        scene = json.loads(r.read())
    assert scene["hand"] == "allegro" and len(scene["joints"]) == 16
    assert {g["mesh"] for g in scene["geoms"]} >= {"base_link.stl", "link_3.0_tip.stl"}
