//! One variant design for ensembles and studies: `--vary LO:HI` is a study
//! sweep of `--variants` steps, `--vary ... --random` draws as a study's
//! uniform `[[random]]` does from the same seed, and floats on integer keys
//! round by one rule.

use ballpass::ensemble::vary::{cases, parse_axis};
use ballpass::study::{Design, StudySpec};

fn study(body: &str) -> Design {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("s.toml");
    std::fs::write(&p, body).unwrap();
    let (spec, _) = StudySpec::load(&p).unwrap();
    Design::new(spec, &p).unwrap()
}

#[test]
fn an_evenly_spaced_vary_is_a_sweep_of_as_many_steps() {
    let n = 7;
    let made = cases(Some("niu2015"), None, &[], &[parse_axis("operating.shaft_rpm=3000:15000").unwrap()], n, None).unwrap();
    let d = study("[study]\npreset = \"niu2015\"\n[[sweep]]\nkey = \"operating.shaft_rpm\"\nfrom = 3000.0\nto = 15000.0\nsteps = 7\n");
    assert_eq!(d.variants(), n);
    for (i, (c, values)) in made.iter().enumerate() {
        // The values ensembles have always had: LO + (HI − LO)·i/(n − 1).
        let want = 3000.0 + (15000.0 - 3000.0) * (i as f64 / (n - 1) as f64);
        assert_eq!(c.operating.shaft_rpm.to_bits(), want.to_bits(), "variant {i}");
        assert_eq!(d.variant(i).unwrap().0.operating.shaft_rpm.to_bits(), want.to_bits(), "study variant {i}");
        assert_eq!(values[0], ("operating.shaft_rpm".to_string(), toml::Value::Float(want)));
    }
}

#[test]
fn random_vary_draws_are_a_studys_uniform_draws_and_keep_the_axis_order() {
    let axes = [parse_axis("traction.model=simple,gupta").unwrap(), parse_axis("traction.mu_inf=0.02:0.08").unwrap(), parse_axis("operating.axial_load_n=1500:2500").unwrap()];
    let made = cases(Some("niu2015"), None, &[], &axes, 6, Some(7)).unwrap();
    let d = study(
        "[study]\npreset = \"niu2015\"\nsamples = 6\nseed = 7\n[[random]]\nkey = \"traction.mu_inf\"\ndistribution = \"uniform\"\nlow = 0.02\nhigh = 0.08\n\
         [[random]]\nkey = \"operating.axial_load_n\"\ndistribution = \"uniform\"\nlow = 1500.0\nhigh = 2500.0\n",
    );
    for (i, (c, values)) in made.iter().enumerate() {
        let (s, _) = d.variant(i).unwrap();
        assert_eq!(c.traction.mu_inf.to_bits(), s.traction.mu_inf.to_bits(), "variant {i}");
        assert_eq!(c.operating.axial_load_n.to_bits(), s.operating.axial_load_n.to_bits(), "variant {i}");
        assert!((0.02..0.08).contains(&c.traction.mu_inf));
        let keys: Vec<&str> = values.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["traction.model", "traction.mu_inf", "operating.axial_load_n"]);
    }
    // A variant's draw does not depend on how many variants run.
    let fewer = cases(Some("niu2015"), None, &[], &axes, 3, Some(7)).unwrap();
    assert_eq!(fewer[2].0.traction.mu_inf.to_bits(), made[2].0.traction.mu_inf.to_bits());
}

#[test]
fn floats_on_integer_keys_round_in_ensembles_and_studies() {
    let made = cases(Some("niu2015"), None, &[], &[parse_axis("bearing.balls=9:12").unwrap()], 4, None).unwrap();
    assert_eq!(made.iter().map(|(c, _)| c.bearing.balls).collect::<Vec<_>>(), [9, 10, 11, 12]);
    assert_eq!(made[1].1[0].1, toml::Value::Integer(10));
    let d = study("[study]\npreset = \"niu2015\"\n[[sweep]]\nkey = \"bearing.balls\"\nfrom = 9.0\nto = 12.0\nsteps = 4\n");
    assert_eq!((0..4).map(|i| d.variant(i).unwrap().0.bearing.balls).collect::<Vec<_>>(), [9, 10, 11, 12]);
}
