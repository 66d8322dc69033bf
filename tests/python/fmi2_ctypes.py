"""A bare FMI 2.0 co-simulation host over ctypes, for hostile tests: every call returns the raw
status (no exceptions), and every message the FMU logs is recorded.

Kept independent of FMPy on purpose: it passes arguments FMPy never would (NaN, 1e300, foreign
states, unsupported optional functions) and reads statuses as plain integers.
"""

from __future__ import annotations

import ctypes as C
import hashlib
import json
import re
import struct
import tempfile
import zipfile
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
LAST_SUCCESSFUL_TIME = 2

# The FMU always calls the logger with format "%s" and one string argument, so a fixed
# signature with that argument receives the message (x86-64 SysV passes it like a normal one).
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)


class CallbackFunctions(C.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", C.c_void_p),
        ("freeMemory", C.c_void_p),
        ("stepFinished", C.c_void_p),
        ("componentEnvironment", C.c_void_p),
    ]


class Library:
    """One FMU's shared library, extracted from its .fmu, with its GUID."""

    def __init__(self, fmu_path: Path):
        self._dir = tempfile.TemporaryDirectory(prefix="hostile-")
        with zipfile.ZipFile(fmu_path) as archive:
            archive.extractall(self._dir.name)
        root = Path(self._dir.name)
        self.model_description = (root / "modelDescription.xml").read_text()
        self.guid = re.search(r'guid="([^"]+)"', self.model_description).group(1)
        identifier = re.search(r'modelIdentifier="([^"]+)"', self.model_description).group(1)
        self.lib = C.CDLL(str(root / "binaries" / "linux64" / f"{identifier}.so"))
        self._declare()

    def value_reference(self, name: str) -> int:
        match = re.search(r'<ScalarVariable[^>]*name="%s"[^>]*valueReference="(\d+)"' % re.escape(name),
                          self.model_description)
        if match is None:
            match = re.search(r'<ScalarVariable[^>]*valueReference="(\d+)"[^>]*name="%s"' % re.escape(name),
                              self.model_description)
        return int(match.group(1))

    def _declare(self):
        L = self.lib
        c = C.c_void_p
        sig = {
            "fmi2Instantiate": (c, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(CallbackFunctions), C.c_int, C.c_int]),
            "fmi2FreeInstance": (None, [c]),
            "fmi2SetupExperiment": (C.c_int, [c, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]),
            "fmi2EnterInitializationMode": (C.c_int, [c]),
            "fmi2ExitInitializationMode": (C.c_int, [c]),
            "fmi2Terminate": (C.c_int, [c]),
            "fmi2Reset": (C.c_int, [c]),
            "fmi2SetDebugLogging": (C.c_int, [c, C.c_int, C.c_size_t, c]),
            "fmi2GetReal": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double)]),
            "fmi2SetReal": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double)]),
            "fmi2GetInteger": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2SetInteger": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2SetBoolean": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2DoStep": (C.c_int, [c, C.c_double, C.c_double, C.c_int]),
            "fmi2CancelStep": (C.c_int, [c]),
            "fmi2GetStatus": (C.c_int, [c, C.c_int, C.POINTER(C.c_int)]),
            "fmi2GetRealStatus": (C.c_int, [c, C.c_int, C.POINTER(C.c_double)]),
            "fmi2GetBooleanStatus": (C.c_int, [c, C.c_int, C.POINTER(C.c_int)]),
            "fmi2GetFMUstate": (C.c_int, [c, C.POINTER(c)]),
            "fmi2SetFMUstate": (C.c_int, [c, c]),
            "fmi2FreeFMUstate": (C.c_int, [c, C.POINTER(c)]),
            "fmi2SerializedFMUstateSize": (C.c_int, [c, c, C.POINTER(C.c_size_t)]),
            "fmi2SerializeFMUstate": (C.c_int, [c, c, C.c_char_p, C.c_size_t]),
            "fmi2DeSerializeFMUstate": (C.c_int, [c, C.c_char_p, C.c_size_t, C.POINTER(c)]),
            "fmi2SetRealInputDerivatives": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_int), C.POINTER(C.c_double)]),
            "fmi2GetRealOutputDerivatives": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_int), C.POINTER(C.c_double)]),
            "fmi2GetDirectionalDerivative": (C.c_int, [c, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double), C.POINTER(C.c_double)]),
        }
        for name, (restype, argtypes) in sig.items():
            f = getattr(L, name)
            f.restype = restype
            f.argtypes = argtypes

    def close(self):
        self._dir.cleanup()


class Instance:
    """One instance with a recording logger. Methods return raw statuses."""

    def __init__(self, library: Library, name: str = "hostile", logging_on: bool = False):
        self.library = library
        self.lib = library.lib
        self.log: list[tuple[int, str, str]] = []

        def logger(env, instance, status, category, fmt, arg):
            text = (arg or b"").decode("utf-8", "replace") if fmt == b"%s" else (fmt or b"").decode()
            self.log.append((status, (category or b"").decode(), text))

        self._logger = LOGGER(logger)
        self._callbacks = CallbackFunctions(self._logger, None, None, None, None)
        self.c = self.lib.fmi2Instantiate(name.encode(), 1, library.guid.encode(), None,
                                          C.byref(self._callbacks), 0, int(logging_on))
        assert self.c, f"fmi2Instantiate failed: {self.log}"

    def free(self):
        if self.c:
            self.lib.fmi2FreeInstance(self.c)
            self.c = None

    def vr(self, name: str) -> int:
        return self.library.value_reference(name)

    def set_real(self, name: str, value: float) -> int:
        vr = C.c_uint(self.vr(name))
        v = C.c_double(value)
        return self.lib.fmi2SetReal(self.c, C.byref(vr), 1, C.byref(v))

    def set_integer(self, name: str, value: int) -> int:
        vr = C.c_uint(self.vr(name))
        v = C.c_int(value)
        return self.lib.fmi2SetInteger(self.c, C.byref(vr), 1, C.byref(v))

    def get_real(self, name: str) -> tuple[int, float]:
        vr = C.c_uint(self.vr(name))
        v = C.c_double(float("nan"))
        status = self.lib.fmi2GetReal(self.c, C.byref(vr), 1, C.byref(v))
        return status, v.value

    def setup(self, start: float = 0.0) -> int:
        return self.lib.fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0)

    def enter(self) -> int:
        return self.lib.fmi2EnterInitializationMode(self.c)

    def exit(self) -> int:
        return self.lib.fmi2ExitInitializationMode(self.c)

    def initialize(self, **reals) -> int:
        """Setup, enter, the given Real parameters/inputs, exit: the first non-OK status or OK."""
        for step in (self.setup, self.enter):
            status = step()
            if status != OK:
                return status
        for name, value in reals.items():
            status = self.set_real(name, value)
            if status != OK:
                return status
        return self.exit()

    def do_step(self, t: float, h: float) -> int:
        return self.lib.fmi2DoStep(self.c, t, h, 1)

    def last_successful_time(self) -> tuple[int, float]:
        v = C.c_double(float("nan"))
        status = self.lib.fmi2GetRealStatus(self.c, LAST_SUCCESSFUL_TIME, C.byref(v))
        return status, v.value

    def get_state(self) -> C.c_void_p:
        s = C.c_void_p(None)
        assert self.lib.fmi2GetFMUstate(self.c, C.byref(s)) == OK, self.log
        return s

    def serialize(self, state: C.c_void_p) -> bytes:
        size = C.c_size_t(0)
        assert self.lib.fmi2SerializedFMUstateSize(self.c, state, C.byref(size)) == OK, self.log
        buffer = C.create_string_buffer(size.value)
        assert self.lib.fmi2SerializeFMUstate(self.c, state, buffer, size.value) == OK, self.log
        return buffer.raw

    def deserialize(self, data: bytes) -> tuple[int, C.c_void_p]:
        s = C.c_void_p(None)
        status = self.lib.fmi2DeSerializeFMUstate(self.c, data, len(data), C.byref(s))
        return status, s

    def free_state(self, state: C.c_void_p) -> int:
        return self.lib.fmi2FreeFMUstate(self.c, C.byref(state))

    def messages(self, status: int | None = None) -> list[str]:
        return [m for s, _, m in self.log if status is None or s == status]


# The serialized FMU state's envelope (magic, version, GUID, payload length, JSON payload,
# first 8 bytes of SHA-256 over all before), as the export layer documents it.
MAGIC = b"FMI2SNAP"


def split_state(data: bytes) -> tuple[bytes, dict]:
    """(header before the payload length, decoded JSON payload) of a serialized state."""
    assert data[:8] == MAGIC
    (guid_len,) = struct.unpack_from("<H", data, 12)
    at = 14 + guid_len
    (length,) = struct.unpack_from("<Q", data, at)
    payload = data[at + 8: at + 8 + length]
    return data[:at], json.loads(payload)


def join_state(header: bytes, payload: dict) -> bytes:
    text = json.dumps(payload).encode()
    body = header + struct.pack("<Q", len(text)) + text
    return body + hashlib.sha256(body).digest()[:8]
