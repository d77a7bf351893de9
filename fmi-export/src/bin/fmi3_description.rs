//! `fmi3-description IN OUT`: writes the FMI 3.0 model description of the FMU whose FMI 2.0
//! source is `IN` (`scripts/build-fmu.sh` puts it into the FMI 3.0 archive), so both archives
//! come from the one source. Exit 2 on a bad description.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: fmi3-description FMI2_MODEL_DESCRIPTION.xml FMI3_OUT.xml");
        std::process::exit(2);
    };
    let result = std::fs::read_to_string(input)
        .map_err(|e| format!("cannot read {input}: {e}"))
        .and_then(|text| fmi_export::build::parse(&text).map_err(|e| format!("{input}: {e}")))
        .and_then(|md| {
            let xml = fmi_export::build::fmi3(&md).to_xml();
            std::fs::write(output, xml).map_err(|e| format!("cannot write {output}: {e}"))
        });
    if let Err(e) = result {
        eprintln!("fmi3-description: {e}");
        std::process::exit(2);
    }
}
