"""The controllers and the closed loop: IMC tuning (eq. 8), the paper's PID, the
two-degree-of-freedom controller (BoostController.fmu), the loop and its step metrics.
Imports only the layers below (core, models)."""

#: The labels of the two controllers, declared once: a grid row's ``controller``, the
#: ``--controller`` option of ``step``, ``calibrate`` and ``grid``, and the keys of the
#: grid summary (report.json).
TWO_DOF = "two_dof"  # the two-degree-of-freedom controller, BoostController.fmu
PAPER_PID = "paper_pid"  # the paper's PID (control/pid.py) on its λ(N), τ_f(N)
CONTROLLERS = (TWO_DOF, PAPER_PID)
