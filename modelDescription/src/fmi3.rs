//! The FMI 3.0 modelDescription written from the same variable table as the FMI 2.0 one.
//!
//! This module owns the mapping of the table onto FMI 3.0 (`fmi3ModelDescription.xsd`,
//! `fmi3Variable.xsd`, `fmi3Type.xsd`): Real becomes Float64, Integer Int32, Enumeration
//! stays Enumeration (read and written with fmi3Get/SetInt64), Boolean stays Boolean; the
//! declared types become `<EnumerationType>`; `<ModelStructure>` lists `<Output>` and
//! `<InitialUnknown>` by value reference; the independent variable `time`, which FMI 3.0
//! requires, is added with value reference [`TIME_VALUE_REFERENCE`] (the layer answers it
//! from its clock). Names, value references, units, ranges and start values are the
//! table's, so the two descriptions agree one to one. What both versions write alike is written
//! by the same code (in the crate root): the root element's attributes, units, enumeration
//! items, log categories, the default experiment, and each variable's attributes, type,
//! range and start value (but a String's start, a child element here).

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

use crate::{digest_token, push_type_attributes, push_variable_attributes, Causality, Kind, ModelDescription};

/// Value reference of the independent variable `time` in every FMI 3 description written
/// here; the tables leave 0 free.
pub const TIME_VALUE_REFERENCE: u32 = 0;

/// The `<CoSimulation>` capabilities of every FMU built on `fmi3-cs`.
#[derive(Debug, Clone, PartialEq)]
pub struct Capabilities {
    /// `canHandleVariableCommunicationStepSize`: whether consecutive `fmi3DoStep` calls may use
    /// different step sizes.
    pub can_handle_variable_communication_step_size: bool,
    /// `canGetAndSetFMUState`: whether `fmi3GetFMUState`, `fmi3SetFMUState` and `fmi3FreeFMUState`
    /// work.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUState`: whether FMU states can be serialized to bytes and back.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivatives`: whether `fmi3GetDirectionalDerivative` is implemented.
    pub provides_directional_derivative: bool,
    /// `providesAdjointDerivatives`: whether `fmi3GetAdjointDerivative` is implemented.
    pub provides_adjoint_derivatives: bool,
    /// `providesIntermediateUpdate`: whether the FMU calls the importer's intermediate-update
    /// callback during `fmi3DoStep`; the inputs are then written with `intermediateUpdate="true"`,
    /// as the importer may set them there.
    pub provides_intermediate_update: bool,
    /// `canReturnEarlyAfterIntermediateUpdate`: whether the FMU honours an early-return request
    /// from the intermediate-update callback, ending the step before its end time.
    pub can_return_early_after_intermediate_update: bool,
    /// `hasEventMode`: whether the importer may use Event Mode (`eventModeUsed` in
    /// `fmi3InstantiateCoSimulation`).
    pub has_event_mode: bool,
    /// `maxOutputDerivativeOrder`: the highest order `fmi3GetOutputDerivatives` provides; 0 for
    /// none.
    pub max_output_derivative_order: u32,
}

impl Capabilities {
    /// What `fmi3-cs` implements: variable steps, FMU states, intermediate update at the
    /// model's internal steps (inputs may be set there); no early return, no event mode, no
    /// derivatives.
    pub const FMI3_CS: Capabilities = Capabilities {
        can_handle_variable_communication_step_size: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: false,
        provides_adjoint_derivatives: false,
        provides_intermediate_update: true,
        can_return_early_after_intermediate_update: false,
        has_event_mode: false,
        max_output_derivative_order: 0,
    };
}

impl ModelDescription {
    /// The FMI 3 `instantiationToken`: a UUID-shaped digest of the FMI 3 text written
    /// without the token and the date, like the FMI 2 GUID.
    pub fn fmi3_instantiation_token(&self) -> String {
        digest_token(&self.write_fmi3_xml(None, None))
    }

    /// The FMI 3.0 modelDescription.xml text, without generationDateAndTime.
    pub fn to_fmi3_xml(&self) -> String {
        self.to_fmi3_xml_with_generation_date(None)
    }

    /// The same with `generationDateAndTime` when given (see
    /// [`crate::insert_generation_date_and_time`], which applies to this text too).
    pub fn to_fmi3_xml_with_generation_date(&self, generation_date_and_time: Option<&str>) -> String {
        let token = self.fmi3_instantiation_token();
        self.write_fmi3_xml(Some(&token), generation_date_and_time)
    }

    fn write_fmi3_xml(&self, token: Option<&str>, generation_date_and_time: Option<&str>) -> String {
        let caps = Capabilities::FMI3_CS;
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        let io = "writing XML into memory";
        let b = |x: bool| if x { "true" } else { "false" };
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).expect(io);

        let root = self.root_element("3.0", token.map(|t| ("instantiationToken", t)), generation_date_and_time);
        w.write_event(Event::Start(root)).expect(io);

        // XSD order: ModelExchange?, CoSimulation?, ScheduledExecution?, UnitDefinitions?,
        // TypeDefinitions?, LogCategories?, DefaultExperiment?, Terminals..., ModelVariables,
        // ModelStructure.
        let cs = &self.co_simulation;
        let mut e = BytesStart::new("CoSimulation");
        e.push_attribute(("modelIdentifier", cs.model_identifier.as_str()));
        e.push_attribute(("needsExecutionTool", b(cs.needs_execution_tool)));
        e.push_attribute(("canBeInstantiatedOnlyOncePerProcess", b(cs.can_be_instantiated_only_once_per_process)));
        e.push_attribute(("canGetAndSetFMUState", b(caps.can_get_and_set_fmu_state)));
        e.push_attribute(("canSerializeFMUState", b(caps.can_serialize_fmu_state)));
        e.push_attribute(("providesDirectionalDerivatives", b(caps.provides_directional_derivative)));
        e.push_attribute(("providesAdjointDerivatives", b(caps.provides_adjoint_derivatives)));
        e.push_attribute((
            "canHandleVariableCommunicationStepSize",
            b(caps.can_handle_variable_communication_step_size),
        ));
        e.push_attribute(("maxOutputDerivativeOrder", caps.max_output_derivative_order.to_string().as_str()));
        e.push_attribute(("providesIntermediateUpdate", b(caps.provides_intermediate_update)));
        e.push_attribute(("canReturnEarlyAfterIntermediateUpdate", b(caps.can_return_early_after_intermediate_update)));
        e.push_attribute(("hasEventMode", b(caps.has_event_mode)));
        w.write_event(Event::Empty(e)).expect(io);

        self.write_unit_definitions(&mut w);

        let types = self.declared_types();
        if !types.is_empty() {
            w.write_event(Event::Start(BytesStart::new("TypeDefinitions"))).expect(io);
            for t in types {
                let mut st = BytesStart::new("EnumerationType");
                st.push_attribute(("name", t.name.as_str()));
                if !t.description.is_empty() {
                    st.push_attribute(("description", t.description.as_str()));
                }
                w.write_event(Event::Start(st)).expect(io);
                Self::write_enumeration_items(&mut w, t);
                w.write_event(Event::End(BytesEnd::new("EnumerationType"))).expect(io);
            }
            w.write_event(Event::End(BytesEnd::new("TypeDefinitions"))).expect(io);
        }

        self.write_log_categories(&mut w);
        self.write_default_experiment(&mut w);

        w.write_event(Event::Start(BytesStart::new("ModelVariables"))).expect(io);
        let mut time = BytesStart::new("Float64");
        time.push_attribute(("name", "time"));
        time.push_attribute(("valueReference", TIME_VALUE_REFERENCE.to_string().as_str()));
        time.push_attribute(("description", "Simulation time"));
        time.push_attribute(("causality", "independent"));
        time.push_attribute(("variability", "continuous"));
        time.push_attribute(("unit", "s"));
        w.write_event(Event::Empty(time)).expect(io);
        for v in &self.variables {
            let element = match &v.kind {
                Kind::Real { .. } => "Float64",
                Kind::Integer { .. } => "Int32",
                Kind::Boolean { .. } => "Boolean",
                Kind::String { .. } => "String",
                Kind::Enumeration { .. } => "Enumeration",
            };
            let mut e = BytesStart::new(element);
            push_variable_attributes(&mut e, v);
            // The layer hands control to the importer at internal steps; what it may set
            // there is the inputs.
            if caps.provides_intermediate_update && v.causality == Causality::Input {
                e.push_attribute(("intermediateUpdate", "true"));
            }
            if let Some(init) = v.initial {
                e.push_attribute(("initial", init.as_str()));
            }
            // FMI 3.0 gives a String's start value as a child element.
            match push_type_attributes(&mut e, &v.kind) {
                None => w.write_event(Event::Empty(e)).expect(io),
                Some(s) => {
                    w.write_event(Event::Start(e)).expect(io);
                    let mut st = BytesStart::new("Start");
                    st.push_attribute(("value", s));
                    w.write_event(Event::Empty(st)).expect(io);
                    w.write_event(Event::End(BytesEnd::new(element))).expect(io);
                }
            }
        }
        w.write_event(Event::End(BytesEnd::new("ModelVariables"))).expect(io);

        // ModelStructure order: Output*, ContinuousStateDerivative*, ClockedState*,
        // InitialUnknown*, EventIndicator*. Dependencies are value references in FMI 3.0.
        w.write_event(Event::Start(BytesStart::new("ModelStructure"))).expect(io);
        let lists: [(&str, Vec<usize>, crate::DependencyList); 2] = [
            ("Output", self.output_indices(), |d| &d.at_communication_points),
            ("InitialUnknown", self.initial_unknown_indices(), |d| &d.at_initialization),
        ];
        for (tag, indices, pick) in lists {
            for i in indices {
                let v = &self.variables[i - 1];
                let mut u = BytesStart::new(tag);
                u.push_attribute(("valueReference", v.value_reference.to_string().as_str()));
                if let Some(deps) = pick(&v.dependencies) {
                    let mut pairs: Vec<(u32, &str)> = deps
                        .iter()
                        .filter_map(|d| {
                            self.variables
                                .iter()
                                .find(|k| k.name == d.known)
                                .map(|k| (k.value_reference, d.kind.as_str()))
                        })
                        .collect();
                    pairs.sort_by_key(|p| p.0);
                    let on = pairs.iter().map(|p| p.0.to_string()).collect::<Vec<_>>().join(" ");
                    let kinds = pairs.iter().map(|p| p.1).collect::<Vec<_>>().join(" ");
                    u.push_attribute(("dependencies", on.as_str()));
                    u.push_attribute(("dependenciesKind", kinds.as_str()));
                }
                w.write_event(Event::Empty(u)).expect(io);
            }
        }
        w.write_event(Event::End(BytesEnd::new("ModelStructure"))).expect(io);
        w.write_event(Event::End(BytesEnd::new("fmiModelDescription"))).expect(io);
        let mut s = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }
}
