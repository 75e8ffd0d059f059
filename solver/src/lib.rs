pub mod model;
pub mod modal;
pub mod stability;
