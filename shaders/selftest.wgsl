// Start-up check that the adapter's compiler kept the Kahan compensation:
// adds `terms` copies of `tiny` to 1 with and without compensation (and
// with a compensation written plainly). Twin: src/cpu/selftest.rs.

#import ballpass::math::kahan

struct SelfTest {
    tiny: f32,
    terms: u32,
    one: f32,
    pad: f32,
}

@group(0) @binding(0) var<uniform> input: SelfTest;
@group(0) @binding(1) var<storage, read_write> result: array<f32, 3>;

// Kahan written plainly, for comparison: what the opaque one protects.
fn kahan_unprotected(yc: vec2<f32>, incr: f32) -> vec2<f32> {
    let corr = incr - yc.y;
    let t = yc.x + corr;
    return vec2<f32>(t, (t - yc.x) - corr);
}

@compute @workgroup_size(1)
fn main() {
    var yc = vec2<f32>(1.0, 0.0);
    var yu = vec2<f32>(1.0, 0.0);
    var plain = 1.0;
    for (var i = 0u; i < input.terms; i++) {
        yc = kahan(yc, input.tiny, input.one);
        yu = kahan_unprotected(yu, input.tiny);
        plain = plain + input.tiny;
    }
    result[0] = yc.x - yc.y;
    result[1] = plain;
    result[2] = yu.x - yu.y;
}
