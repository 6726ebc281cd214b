//! `sheetflow chart`'s library: the charts that put cost, accuracy and stability side by
//! side. [`speed_accuracy`] sweeps a coupled case's settings and charts error against cost,
//! [`stability`] maps the explicit integration's stable region from actual runs. The Pareto
//! front ([`crate::pareto`], which `validate fluid --sweep` shares) and the drawing
//! ([`crate::charts`]) are shared pieces.

pub mod speed_accuracy;
pub mod stability;
