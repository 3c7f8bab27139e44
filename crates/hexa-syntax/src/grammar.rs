//! The pest parser that `grammar/hexa.pest` derives: `HexaParser` and its `Rule`s. The rules'
//! names never reach a user: `parser` renames them in its messages.

#[derive(pest_derive::Parser)]
#[grammar = "../../grammar/hexa.pest"]
pub(crate) struct HexaParser;
