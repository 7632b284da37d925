//! What the learners' integration tests share: the instance of designs/nav2023.toml,
//! the §4.2.3 robot of the navigation task.

use snakec_core::diag::Sources;
use snakec_core::model::Instance;

pub fn instance() -> Instance {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../designs/nav2023.toml");
    let mut s = Sources::default();
    let f = s.add(path, std::fs::read_to_string(path).unwrap());
    let (inst, diags) = snakec_core::check(&s, f, &[]);
    inst.unwrap_or_else(|| panic!("{diags:?}"))
}
