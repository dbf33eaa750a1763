//! Design-space exploration (work in progress).
