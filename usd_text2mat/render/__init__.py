"""Layer 6, render: the differentiable material-ball renderer, stage previews (pyrender) and the HTML review report."""
