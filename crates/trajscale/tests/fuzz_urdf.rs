//! Fuzzing the URDF reader: valid robots mutated at random (bytes cut, fragments repeated,
//! adversarial tokens inserted: deep nesting, entities, quotes, huge and non-finite numbers) must
//! give a model whose dynamics are finite, or a typed error with a short message; never a panic,
//! a stack overflow or a hang. Case count: `FUZZ_CASES` (default 64).

use proptest::prelude::*;
use trajscale::{Dynamics, Multibody};

const SOURCES: [&str; 2] = [
    include_str!("../../../tests/data/urdf/tree.urdf"),
    include_str!("../../../python/trajscale/data/robots/ur5.urdf"),
];

/// Fragments an adversary would insert.
const TOKENS: &[&str] = &[
    "<",
    ">",
    "\"",
    "'",
    "/>",
    "&amp;",
    "&bogus;",
    "&#0;",
    "&#x110000;",
    "<![CDATA[",
    "]]>",
    "<!--",
    "-->",
    "<link name=\"base\"/>",
    "<link name='x'>",
    "</link>",
    "<joint name=\"j\" type=\"revolute\">",
    "</joint>",
    "type='prismatic'",
    "type=\"floating\"",
    "nan",
    "inf",
    "-1e308",
    "1e999",
    "1e-320",
    "0x10",
    "١",
    "\u{feff}",
    "<mimic joint=\"a\"/>",
    "<!DOCTYPE r [<!ENTITY e \"x\">]>",
    "<?xml version='1.1'?>",
];

fn config() -> ProptestConfig {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(64);
    ProptestConfig::with_cases(cases)
}

#[derive(Debug, Clone)]
enum Mutation {
    Cut(usize, usize),
    Repeat(usize, usize, usize),
    Insert(usize, usize),
    Nest(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0usize..200).prop_map(|(a, n)| Mutation::Cut(a, n)),
        (any::<usize>(), 1usize..200, 1usize..50).prop_map(|(a, n, k)| Mutation::Repeat(a, n, k)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), prop_oneof![1usize..100, 10_000usize..100_000]).prop_map(|(a, d)| Mutation::Nest(a, d)),
    ]
}

/// `text` with `m` applied at a char boundary.
fn apply(text: &str, m: &Mutation) -> String {
    let at = |i: usize| {
        let mut i = i % (text.len() + 1);
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    match *m {
        Mutation::Cut(a, n) => {
            let (a, b) = (at(a), at(a.saturating_add(n).min(text.len())));
            let b = b.max(a);
            format!("{}{}", &text[..a], &text[b..])
        }
        Mutation::Repeat(a, n, k) => {
            let (a, b) = (at(a), at(a.saturating_add(n).min(text.len())));
            let b = b.max(a);
            format!("{}{}{}", &text[..a], text[a..b].repeat(k), &text[b..])
        }
        Mutation::Insert(a, t) => format!("{}{}{}", &text[..at(a)], TOKENS[t], &text[at(a)..]),
        Mutation::Nest(a, d) => format!("{}{}{}{}", &text[..at(a)], "<x>".repeat(d), "</x>".repeat(d), &text[at(a)..]),
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_urdfs_load_or_fail_typed(source in 0..SOURCES.len(), mutations in prop::collection::vec(mutation(), 1..4)) {
        let xml = mutations.iter().fold(SOURCES[source].to_string(), |text, m| apply(&text, m));
        match Multibody::from_urdf_str(&xml) {
            Ok(model) => {
                let n = model.dof();
                let mut g = vec![0.0; n];
                model.gravity(&vec![0.1; n], &mut g);
                prop_assert!(g.iter().all(|v| v.is_finite()), "gravity {g:?}");
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(e.field().starts_with("urdf"), "{message}");
                prop_assert!(message.len() < 2000 && !message.contains('\n'), "{message}");
            }
        }
    }
}

#[test]
fn a_urdf_nested_a_million_deep_is_refused_naming_the_depth() {
    let deep = format!("<robot name=\"r\">{}{}</robot>", "<a>".repeat(1_000_000), "</a>".repeat(1_000_000));
    let err = Multibody::from_urdf_str(&deep).unwrap_err().to_string();
    assert!(err.contains("nest deeper than 64"), "{err}");
}

#[test]
fn single_quoted_and_entity_attributes_read_as_double_quoted_ones() {
    // XML allows either quote and character references in attribute values.
    let double = SOURCES[0];
    let single = double.replace('"', "'").replace("type='revolute'", "type='rev&#111;lute'");
    let (a, b) = (Multibody::from_urdf_str(double).unwrap(), Multibody::from_urdf_str(&single).unwrap());
    let (n, q) = (a.dof(), vec![0.3; a.dof()]);
    let (mut ga, mut gb) = (vec![0.0; n], vec![0.0; n]);
    a.gravity(&q, &mut ga);
    b.gravity(&q, &mut gb);
    assert_eq!(a.joint_names(), b.joint_names());
    assert_eq!(ga, gb);
}
