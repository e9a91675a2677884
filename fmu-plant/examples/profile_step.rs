//! 20000 fmi2DoStep calls at h = 1 ms in free flight, for profilers (valgrind --tool=callgrind).
use fmi2_export::testing::Instance;
use heli_plant::HeliPlant;

fn main() {
    let i = Instance::<HeliPlant>::new("profile");
    assert_eq!(i.set_real(&[40], &[0.17]), 0);
    i.initialize();
    let mut t = 0.0;
    for _ in 0..20000 {
        assert_eq!(i.set_real(&[50], &[7.0]), 0);
        assert_eq!(i.do_step(t, 1e-3), 0);
        t += 1e-3;
    }
    println!("{}", i.real(60));
}
