//! The targets of the C ABI: the bodies of `sss_capi::fuzz_bodies` (whose docs state what
//! each asserts), each run under a zero heap budget: the C ABI allocates nothing, and
//! neither do its bodies.

use sss_capi::fuzz_bodies;

use crate::Budget;

/// No heap at all, whatever the input.
const NO_HEAP: Budget = Budget {
    fixed: 0,
    per_byte: 0,
};

/// Target `capi_medium`: [`fuzz_bodies::medium`].
pub fn medium(data: &[u8]) {
    NO_HEAP.check("capi_medium", data.len(), || fuzz_bodies::medium(data));
}

/// Target `capi_dipole`: [`fuzz_bodies::dipole`].
pub fn dipole(data: &[u8]) {
    NO_HEAP.check("capi_dipole", data.len(), || fuzz_bodies::dipole(data));
}

/// Target `capi_stream`: [`fuzz_bodies::stream`].
pub fn stream(data: &[u8]) {
    NO_HEAP.check("capi_stream", data.len(), || fuzz_bodies::stream(data));
}

/// Target `capi_misc`: [`fuzz_bodies::misc`].
pub fn misc(data: &[u8]) {
    NO_HEAP.check("capi_misc", data.len(), || fuzz_bodies::misc(data));
}

/// Target `capi_walk`: [`fuzz_bodies::walk`].
pub fn walk(data: &[u8]) {
    NO_HEAP.check("capi_walk", data.len(), || fuzz_bodies::walk(data));
}

/// Target `capi_eye`: [`fuzz_bodies::eye`].
pub fn eye(data: &[u8]) {
    NO_HEAP.check("capi_eye", data.len(), || fuzz_bodies::eye(data));
}

#[cfg(test)]
mod tests {
    /// Every body of the C ABI is registered in [`crate::TARGETS`] under its name.
    #[test]
    fn every_capi_body_is_a_target() {
        for (name, _) in sss_capi::fuzz_bodies::BODIES {
            assert!(crate::body(name).is_some(), "{name} is not in TARGETS");
        }
    }
}
