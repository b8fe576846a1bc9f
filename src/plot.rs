//! Plots (SVG and PNG) drawn from result data (work in progress).
