"""decode_candump against flexctl decode --csv: every signal's timestamps and values equal the
CSV column's, bit for bit; the summary's counts equal the command's."""
import json

import numpy as np
import pytest

from conftest import cli_error, flexctl, same_bits


def csv_columns(path):
    """The wide CSV by column: (t_ns, t_s, values) of its non-empty cells; float(text) is the
    double nearest the text (t_s) and exact for the values (the writer's round-trip text)."""
    with open(path) as fh:
        names = fh.readline().strip().split(",")[1:]
        columns = {n: ([], [], []) for n in names}
        for line in fh:
            cells = line.rstrip("\n").split(",")
            seconds, fraction = cells[0].split(".")
            t_ns = int(seconds) * 1_000_000_000 + int(fraction)
            for name, cell in zip(names, cells[1:]):
                if cell:
                    columns[name][0].append(t_ns)
                    columns[name][1].append(float(cells[0]))
                    columns[name][2].append(float(cell))
    return names, columns


@pytest.fixture(scope="module")
def sim_log(fj, tmp_path_factory):
    """A CAN log of the simulator (free-motion over the simulated bus), plus lines the decoder
    refuses or does not know: a bad CRC's state frame, an unknown id, a 29-bit frame."""
    log = fj.run_scenario("free-motion")["runs"][""]["can_log"].splitlines()
    lines = log[:4000]
    first_state = next(line for line in lines if " 101#" in line or " 101##" in line)
    corrupt = first_state[:-1] + ("0" if first_state[-1] != "0" else "1")
    lines += [corrupt, "(1.000000) vcan0 444#00", "(1.000001) vcan0 12345678#00"]
    path = tmp_path_factory.mktemp("log") / "can.log"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_every_signal_equals_the_csv_column(fj, sim_log, tmp_path):
    csv = tmp_path / "signals.csv"
    summary = json.loads(flexctl("decode", sim_log, "--csv", csv).stdout)
    names, ref = csv_columns(csv)
    log = fj.decode_candump(str(sim_log))
    assert fj.signal_names() == names
    assert sorted(log["signals"]) == sorted(n for n in names if ref[n][1])
    for name, signal in log["signals"].items():
        t_ns, t_s, values = ref[name]
        assert np.array_equal(signal["t_ns"], np.array(t_ns, dtype=np.int64)), name
        assert same_bits(signal["t_s"], t_s), name
        assert same_bits(signal["value"], values), name
    s = log["summary"]
    for key in ("frames", "accepted", "rejected", "unknown", "not_protocol", "rejected_by_reason"):
        assert s[key] == summary[key], key
    assert s["rejected"] >= 1 and s["unknown"] == 1 and s["not_protocol"] == 1


def test_a_malformed_line_raises_flexctls_message_unless_lenient(fj, tmp_path):
    path = tmp_path / "bad.log"
    path.write_text("(0.000100) vcan0 101#00\nnot a candump line\n")
    message = cli_error("decode", path)
    with pytest.raises(fj.InputError) as raised:
        fj.decode_candump(str(path))
    assert str(raised.value) == message and ":2:" in message
    log = fj.decode_candump(str(path), lenient=True)
    assert log["summary"]["skipped_lines"] == 1 and log["summary"]["frames"] == 1
