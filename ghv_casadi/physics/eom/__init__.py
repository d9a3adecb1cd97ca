"""Equations of motion: rigid body over a flat or a spherical rotating Earth; point mass."""
