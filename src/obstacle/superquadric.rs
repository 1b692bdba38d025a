//! Superquadric surface functions (in progress).
