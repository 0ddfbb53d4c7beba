//! dem2d: 2D discrete-element simulation of structured geophysical media whose elements interact
//! by the elastic-plastic Hertz law with friction of Danylenko & Mykulyak (2009).

pub mod cells;
pub mod contact;
pub mod engine;
pub mod harness;
pub mod report;
pub mod scene;
