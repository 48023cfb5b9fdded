//! The design envelope of joint torques (to be written).
