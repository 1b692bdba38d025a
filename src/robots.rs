//! Robots shipped with elude (in progress).
