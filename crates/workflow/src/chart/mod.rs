//! `sheetflow chart`'s library: the charts that put cost, accuracy and stability side by
//! side. [`speed_accuracy`] sweeps a coupled case's settings and charts error against cost,
//! [`stability`] maps the explicit integration's stable region from actual runs, and
//! [`pareto`] picks the cheapest settings within a tolerance. The drawing itself is the
//! shared writer, [`crate::charts`].

pub mod pareto;
pub mod speed_accuracy;
pub mod stability;
