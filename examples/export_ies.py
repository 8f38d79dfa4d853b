"""The far field of a light field as an IES LM-63 file (and EULUMDAT), read back and checked
against the light field's own intensity:

    python examples/export_ies.py FILE.nfl OUT.ies [--efficacy 683] [--ldt OUT.ldt]

A radiometric file (W) needs a luminous efficacy (lm/W) to become candela; a photometric
one is in lumens already. The export picks the angular grid that holds the flux (within
IesExportOptions().flux_tolerance) unless steps are given.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

import nearfield as nf


def main(argv: list[str]) -> int:
    defaults = nf.IesExportOptions()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("nfl")
    p.add_argument("ies")
    p.add_argument("--efficacy", type=float, default=defaults.efficacy_lm_per_w,
                   help="lm per W, for a radiometric file (default %(default)s: refuse)")
    p.add_argument("--c-step", type=float, default=defaults.c_step_deg, help="degrees (default %(default)s: chosen)")
    p.add_argument("--gamma-step", type=float, default=defaults.gamma_step_deg, help="degrees (default %(default)s: chosen)")
    p.add_argument("--ldt", help="also write EULUMDAT here")
    a = p.parse_args(argv)

    lf = nf.LightField(a.nfl)
    photometric = nf.read_header(a.nfl).units == "photometric"
    if not photometric and a.efficacy is None:
        # The README's files are radiometric (W): candela need an efficacy (issue 32: this
        # was a traceback from the export).
        p.error(f"{a.nfl} is radiometric (W): give --efficacy LM_PER_W to state candela "
                "(683 for light at 555 nm; a white LED is about 300)")
    opt = nf.IesExportOptions(efficacy_lm_per_w=a.efficacy, c_step_deg=a.c_step,
                              gamma_step_deg=a.gamma_step, luminaire=a.nfl.rsplit("/", 1)[-1])
    written = lf.export_ies(a.ies, opt)
    ies = nf.read_ies(a.ies)  # the file as a reader sees it
    print(f"wrote {a.ies}: {len(ies.horizontal_deg)} horizontal x {len(ies.vertical_deg)} vertical angles, "
          f"table flux / light field flux {written.flux_ratio:.4f}, clamped values {written.clamped_values}")

    # Each candela value against the light field's intensity in that direction (type C,
    # optical axis = nadir: gamma from +z; the file's (C, gamma) is the luminaire-frame
    # direction (sin g cos C, -sin g sin C, cos g), far_field.cpp: C runs clockwise seen
    # from the luminaire, as LM-63 views it from above).
    scale = 1.0 if photometric else a.efficacy
    worst = 0.0
    cd = ies.candela
    peak = float(cd.max())
    for ih, c in enumerate(ies.horizontal_deg):
        g = np.radians(np.asarray(ies.vertical_deg))
        cr = math.radians(c)
        d = np.column_stack([np.sin(g) * math.cos(cr), -np.sin(g) * math.sin(cr), np.cos(g)])
        want = np.maximum(lf.intensity(d), 0.0) * scale
        worst = max(worst, float(np.max(np.abs(cd[ih] - want))) / peak)
    print(f"candela table against LightField.intensity: max difference {100 * worst:.3f} % of the peak "
          f"({peak:.6g} cd)")
    if a.ldt:
        ldt = lf.export_eulumdat(a.ldt, nf.EulumdatExportOptions(efficacy_lm_per_w=a.efficacy))
        back = nf.read_eulumdat(a.ldt)
        print(f"wrote {a.ldt}: {len(back.c_deg)} C-planes x {len(back.gamma_deg)} angles, "
              f"lamp flux {back.lamp_flux_lm:.6g} lm, table flux / light field flux {ldt.flux_ratio:.4f}")
    return 0 if worst < 0.01 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
