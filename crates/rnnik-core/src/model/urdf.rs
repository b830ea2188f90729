//! URDF loading (to come).
