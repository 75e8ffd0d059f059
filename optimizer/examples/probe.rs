use wheelrail::toys::friction_toy;
use wheelrail::StabilityModel;
fn main() {
    let t = friction_toy();
    for mu in [0.0, 0.3, 0.4, 0.5, 0.6] {
    let e = t.evaluate(&[("mu".into(), mu)], &[]).unwrap();
    println!("mu {mu}");
    for m in &e.modes { println!("{:8.1} Hz  zeta {:+.4}  {}", m.frequency_hz(), m.zeta(), m.label); } }
    for mu in [0.3, 0.6] {
    for i in 0..13 { let kv = 1e7 * 50f64.powf(i as f64/12.0);
      let mut line = format!("{kv:9.2e}");
      for j in 0..13 { let kl = 5e6 * 50f64.powf(j as f64/12.0);
        let e = t.evaluate(&[("mu".into(), mu),("K_RV".into(),kv),("K_RL".into(),kl)], &[]).unwrap();
        line += &format!(" {:+.3}", e.min_zeta()); }
      println!("{line}"); } }
}
