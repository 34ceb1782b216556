"""Time integrators for the launcher model, kept apart from the model itself."""
