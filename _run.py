import time, json, sys
import numpy as np
from hctctrl import models
from sim.config import SimConfig
from sim.loop import build
from sim.spatial_task import spatial_components
dur = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
sysm = models.spatial_example()
for label, s in [("hct", sysm), ("thrusters_only", sysm.without_cables())]:
    t = time.time()
    loop = build(s, SimConfig(duration=dur), spatial_components(), label=label)
    print(label, "build", round(time.time() - t, 1), "s; posture", np.round(loop.q0, 2), "alpha0", round(loop.alpha0, 1))
    r = loop.run()
    keys = ["status", "force_rms_error_N", "position_rms_error_m", "infeasible_ticks", "real_time_factor", "alpha_max_min_along_path_N"]
    print({k: r.summary[k] for k in keys})
