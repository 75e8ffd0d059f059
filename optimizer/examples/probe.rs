use wheelrail::toys::friction_toy_with_angle;
use wheelrail::StabilityModel;
fn main() {
    let t = friction_toy_with_angle(0.0);
    for kv in [1e7, 5e7, 2e8, 5e8, 2e9] {
        let e = t
            .evaluate(&[("mu".into(), 0.0), ("K_RV".into(), kv)], &[])
            .unwrap();
        println!(
            "{kv:e}: {}",
            e.modes
                .iter()
                .map(|m| format!("{:.0} {}", m.frequency_hz(), &m.label[..7]))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
}
