//! Structure-of-arrays copies of vector arrays, and the C views of them.

use cook_torrance::ffi::{cook_torrance_rgb_soa, cook_torrance_vec3, cook_torrance_vec3_soa};

/// The x, y and z coordinates of `w`, as three arrays.
pub fn split(w: &[cook_torrance_vec3]) -> [Vec<f32>; 3] {
    [
        w.iter().map(|p| p.x).collect(),
        w.iter().map(|p| p.y).collect(),
        w.iter().map(|p| p.z).collect(),
    ]
}

/// The C view of three coordinate arrays.
pub fn view(a: &[Vec<f32>; 3]) -> cook_torrance_vec3_soa {
    cook_torrance_vec3_soa {
        x: a[0].as_ptr(),
        y: a[1].as_ptr(),
        z: a[2].as_ptr(),
    }
}

/// The C view of three output arrays.
pub fn outputs(o: &mut [Vec<f32>; 3]) -> cook_torrance_rgb_soa {
    let [r, g, b] = o;
    cook_torrance_rgb_soa {
        r: r.as_mut_ptr(),
        g: g.as_mut_ptr(),
        b: b.as_mut_ptr(),
    }
}

/// The x, y and z coordinates of Rust vectors, as three arrays.
pub fn split_vec3(w: &[glam::Vec3]) -> [Vec<f32>; 3] {
    [
        w.iter().map(|p| p.x).collect(),
        w.iter().map(|p| p.y).collect(),
        w.iter().map(|p| p.z).collect(),
    ]
}

/// The batch view of three coordinate arrays.
pub fn slices(a: &[Vec<f32>; 3]) -> cook_torrance::batch::Vec3Slices<'_> {
    cook_torrance::batch::Vec3Slices {
        x: &a[0],
        y: &a[1],
        z: &a[2],
    }
}

/// The batch view of three output arrays.
pub fn slices_mut(a: &mut [Vec<f32>; 3]) -> cook_torrance::batch::RgbSlicesMut<'_> {
    let [r, g, b] = a;
    cook_torrance::batch::RgbSlicesMut { r, g, b }
}
