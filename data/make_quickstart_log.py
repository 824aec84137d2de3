"""Regenerate data/quickstart_flight.csv: 60 s of simulated M100-like flight at ~30 Hz.

    python data/make_quickstart_log.py

Known truth: quadsyn.synthetic.TRUE_PARAMS and TRUE_DELAY; 10 % timing jitter, noise of
0.02 m/s on the linear velocities and 0.01 rad/s on the yaw rate, seed 7.
"""

from pathlib import Path

from quadsyn.synthetic import synthetic_flight, to_csv_frame

if __name__ == "__main__":
    d = synthetic_flight(60.0, 30.0, seed=7, jitter=0.1, noise=(0.02, 0.01))
    out = Path(__file__).with_name("quickstart_flight.csv")
    to_csv_frame(d).to_csv(out, index=False, float_format="%.6f")
    print(f"wrote {out} ({len(d['t'])} samples)")
