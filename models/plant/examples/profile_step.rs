//! What the harness asks of the plant in a closed loop at h = 1 ms, 20000 times, in free
//! flight: set both voltages, step, get both sensor voltages. For profilers
//! (valgrind --tool=callgrind).
use fmi_export::testing::Instance;
use heli_plant::HeliPlant;

fn main() {
    let i = Instance::<HeliPlant>::new("profile");
    let start = || {
        assert_eq!(i.set_real(&[40], &[0.17]), 0); // phistart_H = 10 deg
        i.initialize();
    };
    start();
    let (mut t, mut sum) = (0.0, 0.0);
    for k in 0..20000 {
        if k % 200 == 0 && k > 0 {
            // Stay in free flight: start over before an axis reaches a stop.
            assert_eq!(i.reset(), 0);
            start();
            t = 0.0;
        }
        assert_eq!(i.set_real(&[50, 51], &[7.033, 4.343]), 0);
        assert_eq!(i.do_step(t, 1e-3), 0);
        let (status, y) = i.get_real(&[66, 67]);
        assert_eq!(status, 0);
        sum += y[0] + y[1];
        t += 1e-3;
    }
    println!("{sum}");
}
