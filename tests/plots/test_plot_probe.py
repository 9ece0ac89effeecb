#!/usr/bin/python3
"""plots/plot_probe.py on tiny probe tables written here (the columns agent probe writes)."""
import os
import shutil
import tempfile
import unittest

from plots import plot_probe


STATE = ["v_F1", "d_F1", "v_R1", "d_R1", "v_F0", "d_F0", "v_R0", "d_R0", "v_ego", "a_ego"]
HEADER = (["episode", "step"] + STATE + ["steps_to_decision", "lane_change_allowed", "accel_actor_mps2", "accel_log_std",
                              "p_change", "lane_change", "accel_sent_mps2", "traced_accel_mps2", "traced_lane_change"])


def write_table(path, points):
    """Writes (d_F0, d_R1, accel, p_change) points as a probe table, the rest of the state fixed."""
    with open(path, "w") as f:
        f.write(",".join(HEADER) + "\n")
        for d_f0, d_r1, accel, p_change in points:
            state = {name: 10.0 for name in STATE}
            state.update(d_F0=d_f0, d_R1=d_r1)
            row = [38, 330] + [state[n] for n in STATE] + [0, 1, accel, -1.0, p_change, 0, accel, "", ""]
            f.write(",".join(str(v) for v in row) + "\n")
    return path


class PlotProbeTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="plot_probe_test_")
        self.addCleanup(shutil.rmtree, self.tmp)

    def test_one_curve_per_group_value_in_x_order(self):
        path = write_table(os.path.join(self.tmp, "p.csv"),
                           [(20, 0, 1.0, 0.1), (5, 0, -1.0, 0.5), (5, 60, -7.0, 0.9), (20, 60, -3.0, 0.2)])
        curves = plot_probe.read_curves(path, "d_F0", "d_R1")
        self.assertEqual(sorted(curves), [0.0, 60.0])
        self.assertEqual(curves[0.0], [(5.0, -1.0, 0.5), (20.0, 1.0, 0.1)])
        self.assertEqual(curves[60.0], [(5.0, -7.0, 0.9), (20.0, -3.0, 0.2)])
        self.assertEqual(list(plot_probe.read_curves(path, "d_R1")), [None])  # no group: one curve

    def test_figure_is_written_for_several_policies(self):
        a = write_table(os.path.join(self.tmp, "a.csv"), [(5, 0, -1.0, 0.5), (20, 0, 1.0, 0.1)])
        b = write_table(os.path.join(self.tmp, "b.csv"), [(5, 0, -9.0, 0.7), (20, 0, 0.0, 0.0)])
        out = os.path.join(self.tmp, "fig.png")
        plot_probe.main(["--x", "d_F0", "--group", "d_R1", "--out", out, f"A={a}", f"B={b}"])
        with open(out, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_bad_tables_are_named(self):
        path = write_table(os.path.join(self.tmp, "one.csv"), [(5, 0, -1.0, 0.5), (5, 10, -2.0, 0.4)])
        with self.assertRaisesRegex(plot_probe.TableError, r"d_F0 takes one value at d_R1 = 0: sweep it"):
            plot_probe.read_curves(path, "d_F0", "d_R1")
        with self.assertRaisesRegex(plot_probe.TableError, r"missing column\(s\) gap"):
            plot_probe.read_curves(path, "gap")
        bad = os.path.join(self.tmp, "bad.csv")
        with open(path) as f, open(bad, "w") as g:
            g.write(f.read().replace("-2.0", "nan"))
        with self.assertRaisesRegex(plot_probe.TableError, r"bad.csv:3: accel_actor_mps2 is 'nan', not finite"):
            plot_probe.read_curves(bad, "d_R1")
        with self.assertRaisesRegex(plot_probe.TableError, r"expected LABEL=PROBE_CSV"):
            plot_probe.main(["--x", "d_F0", "--out", os.path.join(self.tmp, "x.png"), path])


if __name__ == "__main__":
    unittest.main()
