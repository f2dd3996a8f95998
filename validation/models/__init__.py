"""The models of the plant and their fits: the actuator (eqs. 1-6) and its identification
from bench data, the feedforward map, the eq. 7 step model, synthetic bench data. Imports
only :mod:`validation.core`."""
