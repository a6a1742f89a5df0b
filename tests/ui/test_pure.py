"""Pure parts of the dashboard: the PNG encoder, the address and token rules, the verb's
usage errors."""

from __future__ import annotations

import struct
import zlib
from types import SimpleNamespace

import numpy as np
import pytest
from sugarcoat.cli.app import app
from typer.testing import CliRunner

from sugarcoat.ui.images import compressed_image, encode_png, grid_png, image_png
from sugarcoat.ui.server import UiAddressError, is_loopback, parse_bind, resolve_token


def _decode_png(data: bytes) -> tuple[int, int, int, np.ndarray]:
    """(width, height, colour type, pixels) of an 8-bit, filter-0 PNG."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    while pos < len(data):
        (size,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + size]
        (crc,) = struct.unpack(">I", data[pos + 8 + size:pos + 12 + size])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF
        chunks[kind] = chunks.get(kind, b"") + body
        pos += 12 + size
    w, h, depth, color = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert depth == 8
    channels = {0: 1, 2: 3, 6: 4}[color]
    raw = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), np.uint8).reshape(h, 1 + w * channels)
    assert (raw[:, 0] == 0).all()
    return w, h, color, raw[:, 1:].reshape(h, w, channels)


def test_encode_png_round_trips_grey_rgb_and_rgba() -> None:
    rng = np.random.default_rng(1)
    for shape, color in (((5, 7), 0), ((4, 3, 3), 2), ((2, 9, 4), 6)):
        px = rng.integers(0, 256, shape, dtype=np.uint8)
        w, h, c, got = _decode_png(encode_png(px))
        assert (w, h, c) == (shape[1], shape[0], color)
        assert (got.reshape(px.shape) == px).all()
    with pytest.raises(ValueError):
        encode_png(np.zeros((0, 3), np.uint8))


def _image(encoding: str, w: int, h: int, data: bytes, step: int) -> SimpleNamespace:
    return SimpleNamespace(encoding=encoding, width=w, height=h, step=step, data=data,
                           is_bigendian=0)


def test_image_png_swaps_bgr_and_scales_mono16() -> None:
    bgr = _image("bgr8", 2, 1, bytes([255, 0, 0, 0, 0, 255]), 6)  # blue, red
    _, _, _, px = _decode_png(image_png(bgr))
    assert px[0, 0].tolist() == [0, 0, 255] and px[0, 1].tolist() == [255, 0, 0]
    mono = _image("mono16", 2, 1, np.array([0, 1000], "<u2").tobytes(), 4)
    _, _, _, px = _decode_png(image_png(mono))
    assert px[0, :, 0].tolist() == [0, 255]
    padded = _image("mono8", 2, 2, bytes([1, 2, 99, 3, 4, 99]), 3)  # step > width
    _, _, _, px = _decode_png(image_png(padded))
    assert px[:, :, 0].tolist() == [[1, 2], [3, 4]]
    with pytest.raises(ValueError, match="not drawn"):
        image_png(_image("yuv422", 2, 1, bytes(4), 4))
    with pytest.raises(ValueError):
        image_png(_image("rgb8", 4, 4, bytes(10), 12))  # too few bytes


def test_large_pictures_are_strided_down() -> None:
    big = _image("mono8", 2000, 10, bytes(20000), 2000)
    w, h, _, _ = _decode_png(image_png(big))
    assert w <= 640 and h <= 10


def test_grid_png_draws_free_occupied_and_unknown_bottom_up() -> None:
    grid = SimpleNamespace(info=SimpleNamespace(width=3, height=2), data=[0, 100, -1, 50, 0, 0])
    w, h, _, px = _decode_png(grid_png(grid))
    assert (w, h) == (3, 2)
    assert px[1, :, 0].tolist() == [255, 0, 160]  # row 0 of the map is drawn last
    assert px[0, 0, 0] == 128
    with pytest.raises(ValueError):
        grid_png(SimpleNamespace(info=SimpleNamespace(width=3, height=3), data=[0]))


def test_compressed_images_keep_their_bytes() -> None:
    assert compressed_image(SimpleNamespace(format="jpeg", data=b"\xff\xd8")) == (
        "image/jpeg", b"\xff\xd8")
    assert compressed_image(SimpleNamespace(format="rgb8; png compressed", data=b"x"))[0] \
        == "image/png"
    with pytest.raises(ValueError, match="not drawn"):
        compressed_image(SimpleNamespace(format="tiff", data=b""))


def test_addresses_and_the_token_rule() -> None:
    assert parse_bind("127.0.0.1:8765") == ("127.0.0.1", 8765)
    assert parse_bind(":9000") == ("127.0.0.1", 9000)
    assert parse_bind("9000") == ("127.0.0.1", 9000)
    assert parse_bind("[::1]:80") == ("::1", 80)
    for bad in ("host:", "host:port", "1.2.3.4:70000", ""):
        with pytest.raises(UiAddressError):
            parse_bind(bad)
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.2")
    assert resolve_token("127.0.0.1", None) == (None, False)
    assert resolve_token("127.0.0.1", "t") == ("t", False)
    token, generated = resolve_token("0.0.0.0", None)
    assert generated and token and len(token) >= 20
    assert resolve_token("0.0.0.0", None)[0] != token


def test_sugar_ui_refuses_a_bad_address() -> None:
    res = CliRunner().invoke(app, ["ui", "--bind", "localhost:http"])
    assert res.exit_code == 2
    assert "not an address" in res.stderr and "Traceback" not in res.stderr
    helptext = CliRunner().invoke(app, ["run", "--help"]).stdout
    assert "--ui" in helptext and "--ui-bind" in helptext


class _Node:
    """Enough of an rclpy node for LogTail and LiveParams (nothing is spun)."""

    def create_subscription(self, *args: object, **kwargs: object) -> object:
        return object()

    def destroy_subscription(self, sub: object) -> None:
        pass


def _log(name: str, msg: str, level: int = 20, sec: int = 1) -> SimpleNamespace:
    return SimpleNamespace(name=name, msg=msg, level=level,
                           stamp=SimpleNamespace(sec=sec, nanosec=0))


def test_log_tail_keeps_the_last_lines_of_each_components_loggers() -> None:
    from sugarcoat.limits import MAX_LOG_LINES, LimitError
    from sugarcoat.ui.live import MAX_LOG_TEXT, LogTail, logger_of

    assert logger_of("/front/battery") == "front.battery" and logger_of("/driver") == "driver"
    for bad in (0, MAX_LOG_LINES + 1, True, 2.0):
        with pytest.raises(LimitError):
            LogTail(_Node(), bad)  # type: ignore[arg-type]
    tail = LogTail(_Node(), 3)
    tail.watch("s", "front_battery", "/front/battery")
    tail.watch("s", "driver", "/driver")
    for i in range(5):
        tail._on_log(_log("front.battery", f"line {i}", sec=i))
    tail._on_log(_log("front.battery.planner", "child", 40, sec=9))  # a child logger
    tail._on_log(_log("front", "not a component", sec=9))
    tail._on_log(_log("driver_x", "not the driver", sec=9))
    tail._on_log(_log("driver", "x" * (MAX_LOG_TEXT + 10), 30, sec=10))
    front = tail.lines_of("s", "front_battery")
    assert [x["msg"] for x in front] == ["line 3", "line 4", "child"]
    assert front[-1]["level_name"] == "error" and front[-1]["component"] == "front_battery"
    (driver,) = tail.lines_of("s", "driver")
    assert len(driver["msg"]) == MAX_LOG_TEXT + 1 and driver["level_name"] == "warn"
    assert [x["msg"][:4] for x in tail.lines_of("s", last=2)] == ["chil", "xxxx"]
    taken = tail.take()
    assert len(taken["s"]) == 7 and tail.take() == {}


def test_a_parameter_value_too_large_is_left_out() -> None:
    from sugarcoat.ui.live import MAX_VALUE_JSON, _bounded

    assert _bounded([1.5, 2.5]) == ([1.5, 2.5], "")
    value, why = _bounded("x" * MAX_VALUE_JSON)
    assert value is None and "at most" in why


def test_parameters_not_set_are_left_out() -> None:
    from rcl_interfaces.msg import ParameterType, ParameterValue

    from sugarcoat.ui.live import _values

    got = _values([("speed", ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                            double_value=0.5)),
                   ("limits", ParameterValue(type=ParameterType.PARAMETER_NOT_SET))])
    assert got == {"speed": 0.5}
