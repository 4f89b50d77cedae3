"""TOP, the Tiny Objects Program: the application (engine, simulation, perception, planning,
missions, telemetry and the front ends).

Importing the package sets one process-wide default before torch loads: OpenMP threads that
wait at a barrier spin for 20,000 rounds before they sleep (libgomp spins for 300,000 by
default). On a machine whose cores are shared with other programs the default spin cost
torch's two threads up to ten times their time (a training run: 4 s idle, 19 s beside two busy
processes; 8 s with this), and idle it costs nothing measurable. A value set by the user wins.
"""

import os

os.environ.setdefault("GOMP_SPINCOUNT", "20000")
