#![no_main]

//! The scene parser: any bytes as JSON and as TOML, then built (mesh nodes
//! point at paths that do not exist or at odd ones). Errors must display;
//! a scene that builds must evaluate finite or infinite, never NaN, at a
//! few points.

use libfuzzer_sys::fuzz_target;
use tp_field::scene::Scene;
use tp_field::DVec3;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for parsed in [
        Scene::from_json_str(text, None),
        Scene::from_toml_str(text, None),
    ] {
        match parsed {
            Err(e) => {
                let _ = e.to_string();
            }
            Ok(scene) => match scene.build() {
                Err(e) => {
                    let _ = e.to_string();
                }
                Ok(field) => {
                    for p in [DVec3::ZERO, DVec3::new(0.3, -0.7, 1.1), DVec3::splat(10.0)] {
                        let v = field.value(p);
                        assert!(!v.is_nan(), "NaN at {p}");
                    }
                    let _ = field.bounds();
                }
            },
        }
    }
});
