//! What the harness asks of the controller in a closed loop at h = 1 ms, 20000 times: set both
//! sensor voltages, get both rotor voltages, step. For profilers (valgrind --tool=callgrind).
use fmi_export::testing::Instance;
use heli_controller::HeliController;

fn main() {
    let i = Instance::<HeliController>::new("profile");
    i.initialize();
    let (mut t, mut sum) = (0.0, 0.0);
    for k in 0..20000 {
        let y = 0.5 * (k as f64 * 1e-3).sin();
        assert_eq!(i.set_real(&[1, 2], &[y, 0.1 * y]), 0);
        let mut u = [0.0; 2];
        assert_eq!(i.get_real_into(&[10, 11], &mut u), 0);
        sum += u[0] + u[1];
        assert_eq!(i.do_step(t, 1e-3), 0);
        t += 1e-3;
    }
    println!("{sum}");
}
