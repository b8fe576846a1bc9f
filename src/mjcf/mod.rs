//! MJCF generation: a typed model of the few MJCF elements the five-bar needs, written with
//! quick-xml (never by string concatenation) ([`writer`]). [`five_bar`](mod@five_bar) builds the model of
//! stage2-jump.md §1 from a resolved design.

pub mod five_bar;
pub mod writer;

pub use five_bar::{anchor_patch, five_bar, names};
pub(crate) use writer::*;
