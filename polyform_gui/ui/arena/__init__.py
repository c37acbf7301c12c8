"""The arena plot and its layers; each layer is one pyqtgraph item (or a few), not one per
robot."""
