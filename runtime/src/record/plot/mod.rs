//! SVG plots of a run (written without a plotting dependency).
