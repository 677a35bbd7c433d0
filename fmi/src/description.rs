//! `modelDescription.xml`, read leniently: real exporters write extra
//! attributes, vendor annotations and huge variable lists; only what an
//! importer needs is taken, and what the standard requires is checked
//! (FMI 2.0, section 2.2): at least one interface, each `modelIdentifier`
//! a C identifier (it names the binary: no path in it), unique variable
//! names, one type per value reference (aliases share one), start values
//! of their type, indices into the variable list, and a DefaultExperiment
//! whose numbers are numbers (a positive step and tolerance, a stop after
//! the start). What fails says it is the FMU's, not the user's.

use crate::FmiError;

/// What an FMU's modelDescription.xml says, as far as fsid uses it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiVersion`: fsid reads `2.0`.
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`, checked by the FMU at instantiation.
    pub guid: String,
    /// The `description` attribute: what the model is, in its author's words.
    pub description: Option<String>,
    /// `generationTool`: the exporter.
    pub generation_tool: Option<String>,
    /// The co-simulation interface, if the FMU has one.
    pub co_simulation: Option<Interface>,
    /// The model-exchange interface, if the FMU has one.
    pub model_exchange: Option<Interface>,
    /// The `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
    /// The `<ModelVariables>`, in order (a derivative's index is 1-based into this).
    pub variables: Vec<Variable>,
    /// The continuous states: the `<Derivatives>` listed in `<ModelStructure>`.
    pub number_of_states: usize,
    /// For each state's derivative (in that order), the states it depends
    /// on, by position; `None` unless every derivative lists its
    /// `dependencies` (without them the standard has it depend on all).
    pub state_dependencies: Option<Vec<Vec<usize>>>,
    /// `numberOfEventIndicators`.
    pub number_of_event_indicators: usize,
}

/// One of the FMU's interfaces (co-simulation or model exchange).
#[derive(Debug, Clone, PartialEq)]
pub struct Interface {
    /// The shared library's name under `binaries/<platform>/`.
    pub model_identifier: String,
    /// Whether a process may hold only one instance of it.
    pub can_be_instantiated_only_once_per_process: bool,
}

/// The `<DefaultExperiment>`: the exporter's suggested run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`, s.
    pub start_time: Option<f64>,
    /// `stopTime`, s.
    pub stop_time: Option<f64>,
    /// `tolerance`, relative.
    pub tolerance: Option<f64>,
    /// `stepSize`, s.
    pub step_size: Option<f64>,
}

/// A variable's FMI type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariableType {
    /// `<Real>`.
    Real,
    /// `<Integer>`.
    Integer,
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration>`.
    Enumeration,
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name (`room.T`).
    pub name: String,
    /// Its value reference, by which it is set and read.
    pub value_reference: u32,
    /// `parameter`, `calculatedParameter`, `input`, `output`, `local`, `independent`.
    pub causality: String,
    /// `constant`, `fixed`, `tunable`, `discrete` or `continuous`.
    pub variability: String,
    /// Its type.
    pub kind: VariableType,
    /// Its start value, as written.
    pub start: Option<String>,
    /// The unit: the variable's own, else its `declaredType`'s.
    pub unit: Option<String>,
    /// The unit to show it in (`displayUnit`), the same way.
    pub display_unit: Option<String>,
    /// The `<SimpleType>` it is declared with (`Modelica.SIunits.Temperature`).
    pub declared_type: Option<String>,
    /// Its `description` attribute.
    pub description: Option<String>,
    /// For a derivative, the (1-based) index of the variable it is the derivative of.
    pub derivative: Option<usize>,
}

impl ModelDescription {
    /// Parses a modelDescription.xml's `text`.
    pub fn parse(text: &str) -> Result<Self, FmiError> {
        let bad = |m: String| FmiError::Description(m);
        let doc = roxmltree::Document::parse(text).map_err(|e| bad(format!("not XML ({e})")))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(bad(format!(
                "the root element is <{}>, expected <fmiModelDescription>",
                root.tag_name().name()
            )));
        }
        let attr = |name: &str| root.attribute(name).map(str::to_string);
        let fmi_version = attr("fmiVersion").ok_or_else(|| bad("no fmiVersion".into()))?;
        if !fmi_version.starts_with("2.") {
            return Err(bad(format!(
                "fmiVersion {fmi_version}: fsid imports FMI 2.0"
            )));
        }
        let child = |name: &str| root.children().find(|n| n.has_tag_name(name));
        let interface = |name: &str| {
            child(name).map(|n| -> Result<Interface, FmiError> {
                Ok(Interface {
                    model_identifier: n
                        .attribute("modelIdentifier")
                        .ok_or_else(|| bad(format!("<{name}> has no modelIdentifier")))?
                        .to_string(),
                    can_be_instantiated_only_once_per_process: n
                        .attribute("canBeInstantiatedOnlyOncePerProcess")
                        == Some("true"),
                })
            })
        };
        let default_experiment = match child("DefaultExperiment") {
            Some(n) => default_experiment(n)?,
            None => DefaultExperiment::default(),
        };
        let types = child("TypeDefinitions")
            .map(simple_types)
            .unwrap_or_default();
        let variables = match child("ModelVariables") {
            Some(list) => list
                .children()
                .filter(|n| n.has_tag_name("ScalarVariable"))
                .enumerate()
                .map(|(i, n)| variable(i, n, &types))
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        };
        let derivatives: Vec<roxmltree::Node> = child("ModelStructure")
            .and_then(|m| m.children().find(|n| n.has_tag_name("Derivatives")))
            .map(|d| d.children().filter(|n| n.has_tag_name("Unknown")).collect())
            .unwrap_or_default();
        let number_of_states = derivatives.len();
        let number_of_event_indicators = match attr("numberOfEventIndicators") {
            None => 0,
            Some(v) => v
                .trim()
                .parse()
                .map_err(|_| bad(format!("numberOfEventIndicators=\"{v}\": expected a count")))?,
        };
        if let Some(structure) = child("ModelStructure") {
            check_indices(structure, &variables)?;
        }
        let state_dependencies = dependencies(&derivatives, &variables);
        let description = Self {
            number_of_states,
            state_dependencies,
            number_of_event_indicators,
            fmi_version,
            model_name: attr("modelName").unwrap_or_default(),
            guid: attr("guid").ok_or_else(|| bad("no guid".into()))?,
            description: attr("description"),
            generation_tool: attr("generationTool"),
            co_simulation: interface("CoSimulation").transpose()?,
            model_exchange: interface("ModelExchange").transpose()?,
            default_experiment,
            variables,
        };
        description.check()?;
        Ok(description)
    }

    /// FMI 2.0's rules on what was read (see the module's top comment).
    fn check(&self) -> Result<(), FmiError> {
        let bad = |m: String| Err(FmiError::Description(m));
        let interfaces = [
            ("CoSimulation", &self.co_simulation),
            ("ModelExchange", &self.model_exchange),
        ];
        if interfaces.iter().all(|(_, i)| i.is_none()) {
            return bad("neither <CoSimulation> nor <ModelExchange>: the FMU has no interface to run it through".into());
        }
        for (tag, i) in interfaces {
            let Some(i) = i else { continue };
            if !is_c_identifier(&i.model_identifier) {
                return bad(format!(
                    "<{tag}> modelIdentifier=\"{}\": expected a C identifier (letters, digits, _), as it names the binary: no path, no `..`",
                    i.model_identifier
                ));
            }
        }
        let mut names = std::collections::HashSet::new();
        let mut kinds = std::collections::HashMap::new();
        for (i, v) in self.variables.iter().enumerate() {
            let at = |m: String| bad(format!("ScalarVariable {} (`{}`): {m}", i + 1, v.name));
            if !names.insert(v.name.as_str()) {
                return at("a second variable of this name: names must be unique".into());
            }
            match kinds.insert(v.value_reference, (v.kind, &v.name)) {
                Some((kind, other)) if kind != v.kind => {
                    return at(format!(
                        "valueReference {} is already {other}'s, a {kind:?}: a value reference has one type",
                        v.value_reference
                    ))
                }
                _ => {}
            }
            if let Some(start) = &v.start {
                if !start_parses(v.kind, start) {
                    return at(format!("start=\"{start}\" is not a {:?} value", v.kind));
                }
            }
            if let Some(d) = v.derivative {
                let of = d.checked_sub(1).and_then(|k| self.variables.get(k));
                if !of.is_some_and(|x| x.kind == VariableType::Real) {
                    return at(format!(
                        "derivative=\"{d}\": expected the index (1 to {}) of a Real variable",
                        self.variables.len()
                    ));
                }
            }
        }
        Ok(())
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// `<DefaultExperiment>`'s numbers: absent, or numbers that make a run
/// (a positive step and tolerance, a stop after the start).
fn default_experiment(n: roxmltree::Node) -> Result<DefaultExperiment, FmiError> {
    let number = |a: &str| -> Result<Option<f64>, FmiError> {
        let Some(text) = n.attribute(a) else {
            return Ok(None);
        };
        match text.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(FmiError::Description(format!(
                "<DefaultExperiment> {a}=\"{text}\": expected a finite number"
            ))),
        }
    };
    let e = DefaultExperiment {
        start_time: number("startTime")?,
        stop_time: number("stopTime")?,
        tolerance: number("tolerance")?,
        step_size: number("stepSize")?,
    };
    let bad = |m: String| Err(FmiError::Description(format!("<DefaultExperiment> {m}")));
    for (a, v) in [("stepSize", e.step_size), ("tolerance", e.tolerance)] {
        if let Some(x) = v.filter(|x| *x <= 0.0) {
            return bad(format!("{a}=\"{x}\": expected a positive number"));
        }
    }
    if let (Some(start), Some(stop)) = (e.start_time, e.stop_time) {
        if stop < start {
            return bad(format!(
                "stopTime=\"{stop}\" is before startTime=\"{start}\""
            ));
        }
    }
    Ok(e)
}

/// Every `<Unknown index>` (and its `dependencies`) under
/// `<ModelStructure>` is a 1-based index into the variable list.
fn check_indices(structure: roxmltree::Node, variables: &[Variable]) -> Result<(), FmiError> {
    let n = variables.len();
    for list in structure.children().filter(|c| c.is_element()) {
        for unknown in list.children().filter(|c| c.has_tag_name("Unknown")) {
            let listed = unknown.attribute("index").unwrap_or("");
            let indices = std::iter::once(listed).chain(
                unknown
                    .attribute("dependencies")
                    .into_iter()
                    .flat_map(str::split_whitespace),
            );
            for index in indices {
                if !index
                    .trim()
                    .parse::<usize>()
                    .is_ok_and(|i| (1..=n).contains(&i))
                {
                    return Err(FmiError::Description(format!(
                        "<ModelStructure><{}>: index \"{index}\" (of <Unknown index=\"{listed}\">): expected 1 to {n}, a variable's position",
                        list.tag_name().name()
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Whether `name` is a C identifier.
fn is_c_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Whether `start` is a value of `kind` as the XML schema writes one.
fn start_parses(kind: VariableType, start: &str) -> bool {
    let s = start.trim();
    match kind {
        VariableType::Real => s.parse::<f64>().is_ok(),
        VariableType::Integer | VariableType::Enumeration => s.parse::<i32>().is_ok(),
        VariableType::Boolean => matches!(s, "true" | "false" | "1" | "0"),
        VariableType::String => true,
    }
}

/// Each derivative's dependencies among the states, by state position.
fn dependencies(
    derivatives: &[roxmltree::Node],
    variables: &[Variable],
) -> Option<Vec<Vec<usize>>> {
    let index = |n: &roxmltree::Node| n.attribute("index")?.trim().parse::<usize>().ok();
    // The state of each derivative, as a 1-based variable index.
    let states: Vec<usize> = derivatives
        .iter()
        .map(|d| variables.get(index(d)?.checked_sub(1)?)?.derivative)
        .collect::<Option<_>>()?;
    derivatives
        .iter()
        .map(|d| {
            let listed = d.attribute("dependencies")?;
            Some(
                listed
                    .split_whitespace()
                    .filter_map(|v| v.parse::<usize>().ok())
                    .filter_map(|v| states.iter().position(|s| *s == v))
                    .collect(),
            )
        })
        .collect()
}

/// A `<SimpleType>`'s unit and display unit.
#[derive(Debug, Clone, Default)]
struct SimpleType {
    unit: Option<String>,
    display_unit: Option<String>,
}

/// The `<TypeDefinitions>` by name.
fn simple_types(list: roxmltree::Node) -> std::collections::HashMap<String, SimpleType> {
    list.children()
        .filter(|n| n.has_tag_name("SimpleType"))
        .filter_map(|n| {
            let typed = n.children().find(|c| c.is_element())?;
            let text = |a: &str| typed.attribute(a).map(str::to_string);
            Some((
                n.attribute("name")?.to_string(),
                SimpleType {
                    unit: text("unit"),
                    display_unit: text("displayUnit"),
                },
            ))
        })
        .collect()
}

fn variable(
    i: usize,
    n: roxmltree::Node,
    types: &std::collections::HashMap<String, SimpleType>,
) -> Result<Variable, FmiError> {
    let bad = |m: String| FmiError::Description(format!("ScalarVariable {}: {m}", i + 1));
    let name = n
        .attribute("name")
        .ok_or_else(|| bad("no name".into()))?
        .to_string();
    let value_reference = n
        .attribute("valueReference")
        .and_then(|v| v.trim().parse().ok())
        .ok_or_else(|| bad(format!("`{name}` has no valid valueReference")))?;
    let typed = n
        .children()
        .find(|c| {
            c.is_element()
                && ["Real", "Integer", "Boolean", "String", "Enumeration"]
                    .contains(&c.tag_name().name())
        })
        .ok_or_else(|| bad(format!("`{name}` has no type element (Real, Integer, ...)")))?;
    let kind = match typed.tag_name().name() {
        "Real" => VariableType::Real,
        "Integer" => VariableType::Integer,
        "Boolean" => VariableType::Boolean,
        "String" => VariableType::String,
        _ => VariableType::Enumeration,
    };
    let declared_type = typed.attribute("declaredType").map(str::to_string);
    let declared = declared_type
        .as_ref()
        .and_then(|t| types.get(t))
        .cloned()
        .unwrap_or_default();
    Ok(Variable {
        name,
        value_reference,
        causality: n.attribute("causality").unwrap_or("local").to_string(),
        variability: n
            .attribute("variability")
            .unwrap_or("continuous")
            .to_string(),
        kind,
        start: typed.attribute("start").map(str::to_string),
        unit: typed
            .attribute("unit")
            .map(str::to_string)
            .or(declared.unit),
        display_unit: typed
            .attribute("displayUnit")
            .map(str::to_string)
            .or(declared.display_unit),
        declared_type,
        description: n.attribute("description").map(str::to_string),
        derivative: typed
            .attribute("derivative")
            .and_then(|v| v.trim().parse().ok()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In the style of a Modelica tool's export: namespaces, vendor
    /// annotations, attributes fsid does not know, a derivative list.
    const DYMOLA_LIKE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion="2.0"
  modelName="House.Zone" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" generationTool="Dymola Version 2024x"
  variableNamingConvention="structured" numberOfEventIndicators="2" vendorExtra="yes">
  <CoSimulation modelIdentifier="House_Zone" canHandleVariableCommunicationStepSize="true"
     canBeInstantiatedOnlyOncePerProcess="true" canGetAndSetFMUstate="true"/>
  <UnitDefinitions><Unit name="K"><BaseUnit K="1"/></Unit></UnitDefinitions>
  <VendorAnnotations><Tool name="Dymola"><Anything/></Tool></VendorAnnotations>
  <DefaultExperiment startTime="0.0" stopTime="86400" tolerance="1e-06"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="Q_heat" valueReference="352321536" causality="input" description="heat">
      <Real unit="W" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T_zone" valueReference="335544320" causality="output" variability="continuous" initial="calculated">
      <Real unit="K" min="0.0" nominal="300"/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="16777216" causality="parameter" variability="fixed">
      <Integer start="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs>
    <Derivatives><Unknown index="2"/><Unknown index="3"/></Derivatives></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn a_modelica_export_is_read_for_what_an_importer_needs() {
        let d = ModelDescription::parse(DYMOLA_LIKE).unwrap();
        assert_eq!(d.guid, "{8c4e810f-3df3-4a00-8276-176fa3c9f000}");
        let cs = d.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "House_Zone");
        assert!(cs.can_be_instantiated_only_once_per_process);
        assert!(d.model_exchange.is_none());
        assert_eq!(d.default_experiment.stop_time, Some(86_400.0));
        assert_eq!(d.variables.len(), 3);
        assert_eq!((d.number_of_states, d.number_of_event_indicators), (2, 2));
        let t = d.variable("T_zone").unwrap();
        assert_eq!(
            (t.value_reference, t.causality.as_str(), t.unit.as_deref()),
            (335_544_320, "output", Some("K"))
        );
        assert_eq!(d.variable("n").unwrap().kind, VariableType::Integer);
        assert_eq!(d.variable("Q_heat").unwrap().start.as_deref(), Some("0"));
    }

    #[test]
    fn the_derivatives_dependencies_give_the_jacobian_pattern() {
        // Two states x1, x2 (variables 1, 3), their derivatives (2, 4), an input u (5):
        // der(x1) depends on x1 and u, der(x2) on x1 and x2.
        let xml = r#"<fmiModelDescription fmiVersion="2.0" guid="g"><ModelExchange modelIdentifier="m"/><ModelVariables>
          <ScalarVariable name="x1" valueReference="0"><Real/></ScalarVariable>
          <ScalarVariable name="der(x1)" valueReference="1"><Real derivative="1"/></ScalarVariable>
          <ScalarVariable name="x2" valueReference="2"><Real/></ScalarVariable>
          <ScalarVariable name="der(x2)" valueReference="3"><Real derivative="3"/></ScalarVariable>
          <ScalarVariable name="u" valueReference="4" causality="input"><Real/></ScalarVariable>
          </ModelVariables><ModelStructure><Derivatives>
          <Unknown index="2" dependencies="1 5"/><Unknown index="4" dependencies="1 3"/>
          </Derivatives></ModelStructure></fmiModelDescription>"#;
        let d = ModelDescription::parse(xml).unwrap();
        assert_eq!(d.state_dependencies, Some(vec![vec![0], vec![0, 1]]));
        // One derivative without its list: it depends on everything, so no pattern.
        let d = ModelDescription::parse(&xml.replace(r#" dependencies="1 3""#, "")).unwrap();
        assert_eq!(d.state_dependencies, None);
    }

    #[test]
    fn units_come_from_the_declared_type_unless_the_variable_has_its_own() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" guid="g" description="A room"><ModelExchange modelIdentifier="m"/>
          <TypeDefinitions>
            <SimpleType name="Modelica.SIunits.Temperature"><Real quantity="ThermodynamicTemperature" unit="K" displayUnit="degC"/></SimpleType>
            <SimpleType name="Modelica.SIunits.Position"><Real unit="m"/></SimpleType>
          </TypeDefinitions><ModelVariables>
          <ScalarVariable name="T" valueReference="0"><Real declaredType="Modelica.SIunits.Temperature"/></ScalarVariable>
          <ScalarVariable name="h" valueReference="1"><Real declaredType="Modelica.SIunits.Position" unit="mm"/></ScalarVariable>
          <ScalarVariable name="x" valueReference="2"><Real declaredType="Unknown.Type"/></ScalarVariable>
          </ModelVariables></fmiModelDescription>"#;
        let d = ModelDescription::parse(xml).unwrap();
        assert_eq!(d.description.as_deref(), Some("A room"));
        let t = d.variable("T").unwrap();
        assert_eq!(
            (t.unit.as_deref(), t.display_unit.as_deref()),
            (Some("K"), Some("degC"))
        );
        assert_eq!(
            t.declared_type.as_deref(),
            Some("Modelica.SIunits.Temperature")
        );
        assert_eq!(d.variable("h").unwrap().unit.as_deref(), Some("mm"));
        // A type the description does not define gives no unit, not its name.
        assert_eq!(d.variable("x").unwrap().unit, None);
    }

    /// What FMI 2.0 forbids, each refused with what is wrong and where.
    #[test]
    fn what_breaks_fmi_2_rules_is_refused_naming_it() {
        let refused = |edit: (&str, &str), says: &str| {
            let xml = DYMOLA_LIKE.replace(edit.0, edit.1);
            assert_ne!(xml, DYMOLA_LIKE, "the edit {edit:?} applies");
            let e = ModelDescription::parse(&xml).unwrap_err().to_string();
            assert!(e.contains(says), "{edit:?}: `{e}` should say `{says}`");
        };
        refused(
            ("name=\"n\"", "name=\"T_zone\""),
            "ScalarVariable 3 (`T_zone`): a second variable of this name",
        );
        refused(
            (
                "valueReference=\"16777216\"",
                "valueReference=\"335544320\"",
            ),
            "valueReference 335544320 is already T_zone's, a Real",
        );
        refused(
            ("<Integer start=\"3\"/>", "<Integer start=\"three\"/>"),
            "start=\"three\" is not a Integer value",
        );
        refused(
            (
                "<Real unit=\"W\" start=\"0\"/>",
                "<Real unit=\"W\" start=\"0,5\"/>",
            ),
            "start=\"0,5\" is not a Real value",
        );
        refused(
            ("tolerance=\"1e-06\"", "tolerance=\"1e-06\" stepSize=\"-1\""),
            "<DefaultExperiment> stepSize=\"-1\": expected a positive number",
        );
        refused(
            ("tolerance=\"1e-06\"", "tolerance=\"1e-06\" stepSize=\"0\""),
            "stepSize=\"0\": expected a positive number",
        );
        refused(
            ("stopTime=\"86400\"", "stopTime=\"NaN\""),
            "<DefaultExperiment> stopTime=\"NaN\": expected a finite number",
        );
        refused(
            (
                "<Unknown index=\"2\"/></Outputs>",
                "<Unknown index=\"9\"/></Outputs>",
            ),
            "<ModelStructure><Outputs>: index \"9\"",
        );
        refused(
            (
                "modelIdentifier=\"House_Zone\"",
                "modelIdentifier=\"../../evil\"",
            ),
            "modelIdentifier=\"../../evil\": expected a C identifier",
        );
        refused(
            (
                "modelIdentifier=\"House_Zone\"",
                "modelIdentifier=\"sub/lib\"",
            ),
            "no path, no `..`",
        );
        let start = DYMOLA_LIKE.find("<CoSimulation").unwrap();
        let end = DYMOLA_LIKE.find("<UnitDefinitions>").unwrap();
        refused(
            (&DYMOLA_LIKE[start..end], ""),
            "neither <CoSimulation> nor <ModelExchange>",
        );
    }

    #[test]
    fn what_is_not_fmi_2_says_why() {
        let e = ModelDescription::parse(
            &DYMOLA_LIKE.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\""),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "modelDescription.xml: fmiVersion 3.0: fsid imports FMI 2.0"
        );
        let e = ModelDescription::parse("<a/>").unwrap_err();
        assert!(
            e.to_string().contains("expected <fmiModelDescription>"),
            "{e}"
        );
        let e = ModelDescription::parse(&DYMOLA_LIKE.replace("valueReference=\"16777216\"", ""))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "modelDescription.xml: ScalarVariable 3: `n` has no valid valueReference"
        );
    }
}
