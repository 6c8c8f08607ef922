//! Fuzzes the binary glTF 2.0 reader (.glb containers): any bytes either give a located error or a mesh that
//! passes `meshfilter_testkit::check_reader`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    meshfilter_testkit::check_reader(data, meshfilter_io::Format::Glb);
});
