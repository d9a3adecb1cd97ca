"""Built-in vehicles: the 6-DOF GHV (three equation sets) and the Wang-Stengel longitudinal model."""
