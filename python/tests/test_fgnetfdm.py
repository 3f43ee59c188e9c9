"""rollout-view's FGNetFDM reader against the packet JSBSim's own FlightGear output sends
(``<output type="FLIGHTGEAR">``, FGOutputFG: net_fdm.hxx version 24 in network byte order) over
UDP on the loopback: every field it reads is JSBSim's own property for the state it sent."""

from __future__ import annotations

import math
import socket
from pathlib import Path
from typing import Any

import pytest

import rollout

jsbsim = pytest.importorskip("jsbsim")


def jsbsim_packet(tmp_path: Path, name: str) -> tuple[bytes, Any]:
    """One packet JSBSim sends after a step of ``name`` rolling on the runway, and the FDM (its
    output at 120 Hz, its own step: a packet every step)."""
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(5.0)
    port = rx.getsockname()[1]
    out = tmp_path / "fg_out.xml"
    out.write_text(f'<?xml version="1.0"?>\n<output name="127.0.0.1" type="FLIGHTGEAR" protocol="UDP" '
                   f'port="{port}" rate="120"/>\n')
    f = jsbsim.FGFDMExec(str(jsbsim.get_default_root_dir()))
    f.set_debug_level(0)
    assert f.load_model(name)
    assert f.set_output_directive(str(out))
    f["ic/lat-geod-deg"], f["ic/long-gc-deg"], f["ic/psi-true-deg"] = 37.6213, -122.379, 297.0
    f["ic/h-agl-ft"], f["ic/u-fps"], f["ic/theta-deg"] = 3.0, 40.0, 2.0
    assert f.run_ic()
    for _ in range(200):  # rolling, with the contacts loaded
        f.run()
    rx.setblocking(False)
    try:
        while rx.recv(4096):
            pass
    except BlockingIOError:
        pass
    rx.setblocking(True)
    rx.settimeout(5.0)
    f.run()
    packet = rx.recv(4096)
    rx.close()
    return packet, f


def test_jsbsim_s_flightgear_packet_reads_as_its_own_state(tmp_path: Path) -> None:
    packet, f = jsbsim_packet(tmp_path, "c172x")
    assert len(packet) == 408
    p = rollout.fgnetfdm_decode(packet)
    assert p["version"] == 24
    # The doubles exactly, the floats to their rounding.
    assert p["longitude"] == f["position/long-gc-rad"]
    assert p["latitude"] == f["position/lat-geod-rad"]
    assert p["altitude"] == pytest.approx(f["position/h-sl-ft"] * 0.3048, rel=1e-12)

    def f32(a: float, b: float) -> bool:
        return bool(a == pytest.approx(b, rel=1e-6, abs=1e-6))

    assert f32(p["agl"], f["position/h-agl-ft"] * 0.3048)
    assert f32(p["phi"], f["attitude/phi-rad"]) and f32(p["theta"], f["attitude/theta-rad"])
    assert f32(p["psi"], f["attitude/psi-rad"]) and f32(p["vcas"], f["velocities/vc-kts"])
    assert f32(p["v_body_u"], f["velocities/u-fps"]) and f32(p["v_north"], f["velocities/v-north-fps"])
    assert math.isclose(p["psi"], math.radians(297.0), abs_tol=0.01)
    n = int(f.get_ground_reactions().get_num_gear_units())
    assert p["num_wheels"] == min(3, n)
    for i in range(p["num_wheels"]):
        assert p["wow"][i] == int(f[f"gear/unit[{i}]/WOW"])
        assert f32(p["gear_compression"][i], f[f"gear/unit[{i}]/compression-ft"])
    assert any(p["wow"]) and p["num_engines"] == 1


def test_a_packet_of_another_size_is_refused() -> None:
    with pytest.raises(rollout.RolloutError, match="408 bytes, got 100"):
        rollout.fgnetfdm_decode(bytes(100))
