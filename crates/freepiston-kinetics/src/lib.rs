//! Detailed chemical kinetics (work in progress).
