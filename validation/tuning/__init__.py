"""The controllers' tuning: the paper controller's design chain and λ(N), the grid's
operating points and targets, the two-degree-of-freedom controller's tables. Imports only
the layers below (core, models, control)."""
