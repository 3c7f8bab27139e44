//! `syntax`: the `.ha` text to the tree of `ast`, through the pest grammar in `grammar/hexa.pest`.

pub mod ast;
