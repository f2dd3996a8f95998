"""What the tool takes of the data: the quasi-static rates, the smoothing of ramps and
steps, the rest a step starts from, the share of samples each end of a ramp needs, the
range of p0.
"""

from __future__ import annotations

#: Quasi-static ramps: the position lag |2 - β|·T of eq. 6 and the lag of the
#: actuator chamber pressure are taken to stay below TAU_QS [s]; a ramp is
#: quasi-static when that lag costs at most X_LAG_TOL [%-points] of position and
#: P_LAG_TOL [kPa] of p_wg, i.e. |dx_wg/dt| <= 2 %/s and |dp_wg/dt| <= 3 kPa/s
#: (rates over RATE_WINDOW [s], which averages the sensor noise away).
TAU_QS = 0.5
X_LAG_TOL = 1.0
P_LAG_TOL = 1.5
RATE_WINDOW = 1.0
#: A speed "opens" the wastegate when the position (averaged over RATE_WINDOW)
#: exceeds X_OPEN [%]: below that k and p0 cannot be separated from A and noise.
X_OPEN = 1.0
#: Samples with |p_bc - p_ac| below this [kPa] say nothing about eq. 4's shape.
MIN_SPAN_KPA = 5.0
#: Smoothing of the pressures on ramps [s] (quasi-static: removes the sensor
#: noise from the regressor of eq. 1) and on steps [samples] (short: the boost moves).
RAMP_SMOOTH = 0.5
STEP_SMOOTH = 5
#: With steps the valve's lag is modelled on the ramps (eqs. 1-3 refitted with eq. 6
#: applied, :func:`.static.fit_static_global`), so the position's rate no longer costs
#: |2 - β|·T·rate. What it still costs (the "lag" the model does not cover, per unit rate):
#: - the centred mean of p_wg over RAMP_SMOOTH = W: exact on a straight ramp, off by at
#:   most rate·W/8 where the slope changes from 0 to the rate (at u_max, where p_wg starts
#:   to move; the mean over [-W/2, W/2] of max(0, r·t) is r·W/8), i.e. SMOOTH_LAG = W/8 s;
#: - the uncertainty of the identified lag τ = (2 - β)·T: δτ = T·δβ + |2 - β|·δT (95 %).
#: The lag model covers a ramp while these cost at most X_LAG_TOL:
#: |dx_wg/dt| <= X_LAG_TOL / (SMOOTH_LAG + δτ), about 15 %/s (:func:`.rates.lag_model_limit`);
#: beyond it the ramps are still fitted, with a warning. The chamber-pressure lag is in no
#: model (steps carry no p_wg), so the p_wg limit holds with steps too.
SMOOTH_LAG = RAMP_SMOOTH / 8
#: A step must start with this much time at constant u_wg [s] (the model starts at rest).
REST_TIME = 0.5
#: Minimal share of ramp samples below u_min and above u_max (else that end is not seen).
END_SHARE = 0.005
#: Range of the opening pressure p0 [kPa] (the FMU's range of p0_ref).
P0_RANGE = (50.0, 500.0)
