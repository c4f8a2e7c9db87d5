# SPDX-License-Identifier: BSD-3-Clause
"""Writes the ParaView baselines of the CellProjection plugin tests.

The reference is ParaView's stock Volume representation with the
"Bunyk ray cast" mapper (Select Mapper; not Resample To Image) on the same
scene, camera and transfer functions the tests use:

  xvfb-run -a pvbatch Testing/ParaView/make_baselines.py \
      --baselines Testing/Data/Baseline/ParaView --output /tmp

(PYTHONPATH must hold ParaView's python modules; see
scripts/setup_paraview.sh.) No plugin is loaded.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cpv_common as cp  # noqa: E402


def main():
    args = cp.parse_args()
    os.makedirs(args.baselines, exist_ok=True)
    view = cp.make_view()
    rep = cp.show(cp.make_scene(), view, "Volume")
    rep.SelectMapper = "Bunyk ray cast"
    for state in cp.STATES:
        cp.apply_state(rep, view, state)
        path = os.path.join(args.baselines, "cp_%s.png" % state)
        cp.render_to(view, path)
        print("wrote", path)


main()
