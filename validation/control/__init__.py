"""The controllers and the closed loop: IMC tuning (eq. 8), the paper's PID, the
two-degree-of-freedom controller (BoostController.fmu), the loop and its step metrics.
Imports only the layers below (core, models)."""
