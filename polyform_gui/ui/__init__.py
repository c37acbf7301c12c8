"""Desktop application (PySide6 + pyqtgraph)."""
