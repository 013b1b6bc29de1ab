"""``kt bench runtime`` builds the WM it claims and really arbitrates it every tick."""

from typer.testing import CliRunner

from cli.bench.runtime import BenchPort, synthetic_ltm
from cli.main import app
from ktdsl.runtime.ltm import NodeKind
from ktdsl.runtime.supervisor import Supervisor


def test_synthetic_wm_has_the_requested_concrete_behaviours_and_winners_change():
    tables = [{f"obj{i}": (i * 0.37 + k) % 2.5 for i in range(50)} for k in range(8)]
    port = BenchPort(tables)
    sup = Supervisor(synthetic_ltm(1000), port)
    for _ in range(8):
        sup.tick()
        port.tick += 1
    assert sum(1 for n in sup.wm if n.kind is NodeKind.SEGMENT) == 1000
    assert port.dispatches > 1  # distances move, so the arm's winner moves


def test_cli_prints_one_row_per_size():
    result = CliRunner().invoke(app, ["bench", "runtime", "--size", "100", "--size", "200", "--ticks", "5",
                                      "--format", "json"])
    assert result.exit_code == 0, result.output
    assert '"behaviours": 200' in result.output


def test_cli_rejects_bad_format():
    result = CliRunner().invoke(app, ["bench", "runtime", "--format", "xml"])
    assert result.exit_code == 2
