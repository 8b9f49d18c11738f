//! (datasets: in progress)
