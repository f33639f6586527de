"""Report layer: every figure (the only place that imports matplotlib), text formatting and the
HTML/Markdown report."""
