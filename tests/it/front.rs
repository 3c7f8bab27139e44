//! The front end: parsing, checking, diagnostics, the behaviour graph, and the CLI commands
//! `check` and `graph`. The snapshot cases live in `tests/ui/`.

use hexa::sema::model::{Port, Source, TExprKind, Value};
use hexa::syntax::ast::Type;

fn load_clean(path: &str) -> hexa::sema::model::Model {
    let src = std::fs::read_to_string(path).unwrap();
    let loaded = hexa::load(&src, &[]);
    assert!(
        loaded.diagnostics.is_empty(),
        "{path}: {:#?}",
        loaded.diagnostics
    );
    loaded.model.expect("a clean file gives a model")
}

#[test]
fn front_navigation_example_builds_the_model_language_md_describes() {
    let m = load_clean("automata/navigation.ha");
    assert_eq!(m.name, "navigation");
    assert_eq!(m.params.len(), 8);
    assert_eq!(m.behaviours.len(), 5);
    assert_eq!(m.edges.len(), 10);
    assert_eq!(m.edges[0].source, Source::Any);
    assert_eq!(m.behaviours[m.initial.index()].name, "goal_attraction");
    assert!(m.drives_robot());
    assert_eq!(
        m.inputs[m.input_for(Port::SensorDetected).unwrap().index()].ty,
        Type::Bool
    );
    // `progress` holds one `entry(...)`.
    assert_eq!(m.entries.len(), 1);
    let zeta = m.params.iter().find(|p| p.name == "zeta").unwrap();
    assert_eq!(zeta.value, Value::Real(10000.0));
    // Definitions refer only to earlier ones.
    for (i, l) in m.lets.iter().enumerate() {
        l.value.walk(&mut |e| {
            if let TExprKind::Let(id) = e.kind {
                assert!(id.index() < i, "{} uses a later definition", l.name);
            }
        });
    }
}

#[test]
fn front_bouncing_ball_example_builds_its_model() {
    let m = load_clean("automata/bouncing_ball.ha");
    assert_eq!(m.vars.len(), 2);
    assert_eq!(m.behaviours[0].flows.len(), 2);
    assert_eq!(m.behaviours[0].invariants.len(), 1);
    assert_eq!(m.edges[0].resets.len(), 1);
    assert!(!m.drives_robot());
}
