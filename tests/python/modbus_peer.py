"""Third-party Modbus RTU peer (pymodbus) for the conformance tests.

client PORT MAP EXPECT  checks a controller (unit 1, freshly booted, not homed)
                        against the register map MAP (JSON from the shared table):
                        values, i32 word order, FC 03/04/06/16/08/43, exceptions,
                        silence for other unit ids, broadcast. Prints one JSON
                        object {"passed": [...], "failed": [...]}; exit 1 on failure.
server PORT MAP VALUES  serves unit 1 with the registers of MAP holding VALUES
                        (JSON {name: raw}, others their default; names listed in
                        "__omit__" are left out); addresses not served are invalid.
                        Prints "ready" and serves until killed.

The map and the expected values come from the Rust side (formwork_shared), so this
script holds no register numbers of its own.
"""

import json
import sys
import time

from pymodbus import FramerType
from pymodbus.client import ModbusSerialClient
from pymodbus.exceptions import ModbusException

BAUD = 115200


def words_of(reg, raw):
    """Raw value -> register words (i32 high word first)."""
    if reg["words"] == 2:
        u = raw & 0xFFFFFFFF
        return [u >> 16, u & 0xFFFF]
    return [raw & 0xFFFF]


def value_of(reg, words):
    """Register words -> raw value (i32 signed, high word first)."""
    if reg["words"] == 2:
        u = (words[0] << 16) | words[1]
        return u - (1 << 32) if u & 0x80000000 else u
    return words[0]


class Checks:
    def __init__(self):
        self.passed, self.failed = [], []

    def check(self, name, ok, detail=""):
        (self.passed if ok else self.failed).append(
            name if ok else {"check": name, "detail": str(detail)}
        )


def exception_code(rr):
    """The exception code of a response, None for a normal response."""
    return getattr(rr, "exception_code", None) if rr.isError() else None


def call(fn, *args, **kwargs):
    """A request; None when no (valid) response arrived."""
    try:
        rr = fn(*args, **kwargs)
    except ModbusException:
        return None
    if rr is None or (rr.isError() and getattr(rr, "exception_code", None) is None):
        return None
    return rr


def run_client(port, regmap, expect):
    by_name = {r["name"]: r for r in regmap}
    c = ModbusSerialClient(
        port, framer=FramerType.RTU, baudrate=BAUD, parity="N", stopbits=2,
        timeout=0.3, retries=2,
    )
    if not c.connect():
        print(json.dumps({"passed": [], "failed": [{"check": "connect", "detail": port}]}))
        return 1
    k = Checks()

    # Every readable register, one by one, holds its expected or default value.
    for r in regmap:
        rr = call(c.read_holding_registers, r["addr"], count=r["words"], device_id=1)
        if rr is None or rr.isError():
            k.check(f"read {r['name']}", False, rr)
            continue
        v = value_of(r, rr.registers)
        if r["name"] in expect:
            k.check(f"{r['name']} = {expect[r['name']]}", v == expect[r["name"]], v)
        elif r["access"] == "rw":
            k.check(f"{r['name']} reads its default", v == r["default"], v)
        else:
            k.check(f"read {r['name']}", True)

    # One address space: FC 04 reads what FC 03 reads.
    first, last = by_name[regmap[0]["name"]], by_name["STATE"]
    n = last["addr"] + last["words"] - first["addr"]
    a = call(c.read_holding_registers, first["addr"], count=n, device_id=1)
    b = call(c.read_input_registers, first["addr"], count=n, device_id=1)
    k.check("FC 04 = FC 03", a is not None and b is not None and a.registers == b.registers)

    # Writes: an i32 with FC 16 (high word first), a u16 with FC 06.
    i32 = next(
        r for r in regmap
        if r["access"] == "rw" and r["words"] == 2 and r["name"] != "TARGET_LENGTH"
        and r["default"] < r["max"] < 2**31 - 1
    )
    new = min(i32["max"], i32["default"] + 12345)
    rr = call(c.write_registers, i32["addr"], words_of(i32, new), device_id=1)
    back = call(c.read_holding_registers, i32["addr"], count=2, device_id=1)
    k.check(f"FC 16 writes {i32['name']}", rr is not None and not rr.isError()
            and back is not None and value_of(i32, back.registers) == new, back)
    u16 = by_name["WATCHDOG_TIMEOUT"]
    rr = call(c.write_register, u16["addr"], u16["default"] + 7, device_id=1)
    back = call(c.read_holding_registers, u16["addr"], count=1, device_id=1)
    k.check("FC 06 writes WATCHDOG_TIMEOUT", rr is not None and not rr.isError()
            and back is not None and back.registers[0] == u16["default"] + 7, back)

    # Exceptions.
    covered = set()
    for r in regmap:
        covered.update(range(r["addr"], r["addr"] + r["words"]))
    unmapped = next(a for a in range(0, 0x10000) if a not in covered)
    rr = call(c.read_holding_registers, unmapped, count=1, device_id=1)
    k.check("unmapped address -> 02", rr is not None and exception_code(rr) == 2, rr)
    uptime = by_name["UPTIME"]
    rr = call(c.read_holding_registers, uptime["addr"], count=1, device_id=1)
    k.check("half an i32 -> 02", rr is not None and exception_code(rr) == 2, rr)
    state = by_name["STATE"]
    rr = call(c.write_register, state["addr"], 3, device_id=1)
    k.check("write read-only -> 02", rr is not None and exception_code(rr) == 2, rr)
    rr = call(c.write_register, i32["addr"], 0, device_id=1)
    k.check("FC 06 on an i32 -> 02", rr is not None and exception_code(rr) == 2, rr)
    rr = call(c.write_registers, i32["addr"], words_of(i32, i32["max"] + 1), device_id=1)
    k.check("out of range -> 03", rr is not None and exception_code(rr) == 3, rr)
    target = by_name["TARGET_LENGTH"]
    rr = call(c.write_registers, target["addr"], words_of(target, expect["target_ok"]), device_id=1)
    k.check("target before homing -> 04", rr is not None and exception_code(rr) == 4, rr)
    rr = call(c.read_coils, 0, count=1, device_id=1)
    k.check("unsupported function -> 01", rr is not None and exception_code(rr) == 1, rr)

    # FC 08 echo and FC 43/14 identification.
    rr = call(c.diag_query_data, b"\x12\x34", device_id=1)
    k.check("FC 08/00 echoes", rr is not None and not rr.isError()
            and bytes(rr.message)[-2:] == b"\x12\x34", rr)
    rr = call(c.read_device_information, device_id=1)
    info = getattr(rr, "information", {}) if rr is not None else {}
    k.check("FC 43/14 vendor, product, version", all(i in info and info[i] for i in (0, 1, 2)), info)

    # Another unit id gets silence; a broadcast write is executed without a reply.
    rr = call(c.read_holding_registers, state["addr"], count=1, device_id=expect["absent_unit"])
    k.check("other unit id -> silence", rr is None, rr)
    c.write_register(u16["addr"], u16["default"] + 9, device_id=0, no_response_expected=True)
    time.sleep(0.1)  # the turnaround delay a master keeps after a broadcast
    back = call(c.read_holding_registers, u16["addr"], count=1, device_id=1)
    k.check("broadcast write executed", back is not None and not back.isError()
            and back.registers[0] == u16["default"] + 9, back)
    c.close()
    print(json.dumps({"passed": k.passed, "failed": k.failed}))
    return 1 if k.failed else 0


def run_server(port, regmap, values):
    from pymodbus.pdu.device import ModbusDeviceIdentification
    from pymodbus.server import StartSerialServer
    from pymodbus.simulator import DataType, SimData, SimDevice

    omit = set(values.pop("__omit__", []))
    blocks = []
    for r in regmap:
        if r["name"] in omit:
            continue
        raw = values.get(r["name"], r["default"])
        blocks.append(SimData(r["addr"], values=words_of(r, raw), datatype=DataType.REGISTERS))
    identity = ModbusDeviceIdentification(
        info_name={"VendorName": "pymodbus", "ProductCode": "peer", "MajorMinorRevision": "3"}
    )
    device = SimDevice(id=1, simdata=blocks, identity=identity)
    print("ready", flush=True)
    StartSerialServer(
        device, framer=FramerType.RTU, port=port, baudrate=BAUD, parity="N", stopbits=2,
        ignore_missing_devices=True,
    )
    return 0


def main(argv):
    if len(argv) != 5 or argv[1] not in ("client", "server"):
        print(__doc__, file=sys.stderr)
        return 2
    regmap = json.loads(argv[3])
    extra = json.loads(argv[4])
    if argv[1] == "client":
        return run_client(argv[2], regmap, extra)
    return run_server(argv[2], regmap, extra)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
