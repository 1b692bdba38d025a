//! Obstacle motion (in progress).
