//! Validated modules → one module: a scene's shapes, each compiled from the
//! same skeleton, linked so that what they share (the skeleton's helpers,
//! the uniforms, `vs_main`) is there once and what differs (each shape's
//! generated functions, tables and entry points) once per shape. The
//! module's size then grows with the shapes, not with the solids.
//!
//! Every module-level item is copied in with its handles remapped, and an
//! item whose remapped definition is one the linked module holds already
//! is that item (types, constant expressions, constants, globals and
//! functions alike, in arena order, so that callees and operands precede
//! their users). An entry point that differs between modules is named
//! with that module's suffix; one they all share keeps its name. Names the
//! shapes' functions share are told apart by each back end's namer.
//! Items are compared by their `Debug` text, spans included: two items
//! alike but for where their text stood stay two (sharing missed, never a
//! wrong one).

use naga::{
    ArraySize, Block, Constant, EntryPoint, Expression, Function, GlobalVariable, Handle, Module,
    Override, Span, Statement, Type, TypeInner,
};
use std::collections::HashMap;

/// Why modules could not be linked: an item the linker does not know how
/// to copy (a compiler bug: tpps's skeleton uses none).
#[derive(Debug)]
pub(crate) struct LinkError(pub String);

/// The handles of one module's items in the linked module.
#[derive(Default)]
struct Maps {
    types: Vec<Handle<Type>>,
    expressions: Vec<Handle<Expression>>,
    constants: Vec<Handle<Constant>>,
    overrides: Vec<Handle<Override>>,
    globals: Vec<Handle<GlobalVariable>>,
    functions: Vec<Handle<Function>>,
}

/// The linked module as it grows, with an index of what it holds.
#[derive(Default)]
struct Linker {
    module: Module,
    expressions: HashMap<String, Handle<Expression>>,
    constants: HashMap<String, Handle<Constant>>,
    overrides: HashMap<String, Handle<Override>>,
    globals: HashMap<String, Handle<GlobalVariable>>,
    functions: HashMap<String, Handle<Function>>,
}

/// The linked module, and what each module's entry points are called in it.
pub(crate) struct Linked {
    pub module: Module,
    /// For each module, its entry points' names in the linked module, in
    /// its order.
    pub entry_points: Vec<Vec<String>>,
    /// For each module, the linked handle of each of its functions, in its
    /// arena's order.
    pub functions: Vec<Vec<Handle<Function>>>,
}

/// Links `modules` into one; module k's entry points that differ from the
/// others' are named with `suffixes[k]`.
pub(crate) fn link(modules: &[&Module], suffixes: &[String]) -> Result<Linked, LinkError> {
    let mut linker = Linker::default();
    let mut entry_points: Vec<Vec<EntryPoint>> = Vec::with_capacity(modules.len());
    let mut functions = Vec::with_capacity(modules.len());
    for module in modules {
        // What the skeleton never uses has no copy.
        let unused = format!("{:?}", module.special_types)
            != format!("{:?}", naga::SpecialTypes::default())
            || module.entry_points.iter().any(|e| {
                e.workgroup_size_overrides.is_some()
                    || e.mesh_info.is_some()
                    || e.task_payload.is_some()
                    || e.incoming_ray_payload.is_some()
            });
        if unused {
            return Err(LinkError(
                "a module with special types or a compute, mesh or ray stage".to_string(),
            ));
        }
        let maps = linker.take(module)?;
        entry_points.push(
            module
                .entry_points
                .iter()
                .map(|e| {
                    let mut e = e.clone();
                    maps.function(&mut e.function);
                    e
                })
                .collect(),
        );
        functions.push(maps.functions);
    }
    // An entry point every module has alike is one; any other is each
    // module's own.
    let texts: Vec<Vec<String>> = entry_points
        .iter()
        .map(|points| points.iter().map(|p| format!("{p:?}")).collect())
        .collect();
    let mut names = Vec::with_capacity(modules.len());
    for (k, points) in entry_points.iter().enumerate() {
        let mut own = Vec::with_capacity(points.len());
        for (point, text) in points.iter().zip(&texts[k]) {
            let shared = texts.iter().all(|others| others.contains(text));
            let mut point = point.clone();
            if !shared {
                point.name += &suffixes[k];
            }
            own.push(point.name.clone());
            if !shared || k == 0 {
                linker.module.entry_points.push(point);
            }
        }
        names.push(own);
    }
    Ok(Linked {
        module: linker.module,
        entry_points: names,
        functions,
    })
}

impl Linker {
    /// Copies `module`'s items in (but its entry points), sharing what the
    /// linked module holds already.
    fn take(&mut self, module: &Module) -> Result<Maps, LinkError> {
        let mut maps = Maps::default();
        for (_, ty) in module.types.iter() {
            let inner = maps.type_inner(&ty.inner)?;
            let linked = Type {
                name: ty.name.clone(),
                inner,
            };
            maps.types
                .push(self.module.types.insert(linked, Span::UNDEFINED));
        }
        // Overrides and constants refer to constant expressions, and those
        // to earlier constants: each in arena order, expressions as the
        // items they serve need them.
        for (h, expr) in module.global_expressions.iter() {
            let linked = maps.global_expression(expr, h)?;
            let key = format!("{linked:?}");
            let handle = *self.expressions.entry(key).or_insert_with(|| {
                self.module
                    .global_expressions
                    .append(linked, Span::UNDEFINED)
            });
            maps.expressions.push(handle);
            // The constants and overrides whose values are ready now.
            while let Some((c, constant)) = module.constants.iter().nth(maps.constants.len()) {
                if constant.init.index() > h.index() {
                    break;
                }
                debug_assert_eq!(c.index(), maps.constants.len());
                let linked = Constant {
                    name: constant.name.clone(),
                    ty: maps.types[constant.ty.index()],
                    init: maps.expressions[constant.init.index()],
                };
                let key = format!("{linked:?}");
                let handle = *self
                    .constants
                    .entry(key)
                    .or_insert_with(|| self.module.constants.append(linked, Span::UNDEFINED));
                maps.constants.push(handle);
            }
        }
        if maps.constants.len() != module.constants.len() {
            return Err(LinkError("a constant without a value".to_string()));
        }
        for (_, o) in module.overrides.iter() {
            let linked = Override {
                name: o.name.clone(),
                id: o.id,
                ty: maps.types[o.ty.index()],
                init: o.init.map(|e| maps.expressions[e.index()]),
            };
            let key = format!("{linked:?}");
            let handle = *self
                .overrides
                .entry(key)
                .or_insert_with(|| self.module.overrides.append(linked, Span::UNDEFINED));
            maps.overrides.push(handle);
        }
        for (_, g) in module.global_variables.iter() {
            let linked = GlobalVariable {
                name: g.name.clone(),
                space: g.space,
                binding: g.binding,
                ty: maps.types[g.ty.index()],
                init: g.init.map(|e| maps.expressions[e.index()]),
                memory_decorations: g.memory_decorations,
            };
            let key = format!("{linked:?}");
            let handle = *self
                .globals
                .entry(key)
                .or_insert_with(|| self.module.global_variables.append(linked, Span::UNDEFINED));
            maps.globals.push(handle);
        }
        for (_, f) in module.functions.iter() {
            let mut linked = f.clone();
            maps.function(&mut linked);
            let key = format!("{linked:?}");
            let handle = *self
                .functions
                .entry(key)
                .or_insert_with(|| self.module.functions.append(linked, Span::UNDEFINED));
            maps.functions.push(handle);
        }
        Ok(maps)
    }
}

impl Maps {
    fn type_inner(&self, inner: &TypeInner) -> Result<TypeInner, LinkError> {
        let mut inner = inner.clone();
        match &mut inner {
            TypeInner::Pointer { base, .. } | TypeInner::BindingArray { base, .. } => {
                *base = self.types[base.index()]
            }
            TypeInner::Array { base, size, .. } => {
                *base = self.types[base.index()];
                // Types are copied before overrides (which have types).
                if let ArraySize::Pending(_) = size {
                    return Err(LinkError("an array sized by an override".to_string()));
                }
            }
            TypeInner::Struct { members, .. } => {
                for m in members {
                    m.ty = self.types[m.ty.index()];
                }
            }
            _ => {}
        }
        Ok(inner)
    }

    /// A constant expression of the module, its operands among the linked
    /// module's: the kinds a constant-baked module holds.
    fn global_expression(
        &self,
        expr: &Expression,
        at: Handle<Expression>,
    ) -> Result<Expression, LinkError> {
        let earlier = |h: &Handle<Expression>| self.expressions[h.index()];
        Ok(match expr {
            Expression::Literal(l) => Expression::Literal(*l),
            Expression::Constant(c) => match self.constants.get(c.index()) {
                Some(&linked) => Expression::Constant(linked),
                None => {
                    return Err(LinkError(format!(
                        "the constant expression {at:?} reads a constant defined after it"
                    )))
                }
            },
            Expression::ZeroValue(ty) => Expression::ZeroValue(self.types[ty.index()]),
            Expression::Compose { ty, components } => Expression::Compose {
                ty: self.types[ty.index()],
                components: components.iter().map(earlier).collect(),
            },
            Expression::Splat { size, value } => Expression::Splat {
                size: *size,
                value: earlier(value),
            },
            other => {
                return Err(LinkError(format!(
                    "the constant expression {at:?} ({other:?}) has no copy"
                )))
            }
        })
    }

    /// A function of the module, its module-level handles remapped (its own
    /// expressions, locals and statements keep theirs).
    fn function(&self, f: &mut Function) {
        for argument in &mut f.arguments {
            argument.ty = self.types[argument.ty.index()];
        }
        if let Some(result) = &mut f.result {
            result.ty = self.types[result.ty.index()];
        }
        for (_, local) in f.local_variables.iter_mut() {
            local.ty = self.types[local.ty.index()];
        }
        for (_, expr) in f.expressions.iter_mut() {
            self.expression(expr);
        }
        self.block(&mut f.body);
        f.diagnostic_filter_leaf = None;
    }

    /// Every variant that holds a module-level handle.
    fn expression(&self, expr: &mut Expression) {
        match expr {
            Expression::Constant(c) => *c = self.constants[c.index()],
            Expression::Override(o) => *o = self.overrides[o.index()],
            Expression::GlobalVariable(g) => *g = self.globals[g.index()],
            Expression::CallResult(f) => *f = self.functions[f.index()],
            Expression::ZeroValue(ty)
            | Expression::Compose { ty, .. }
            | Expression::AtomicResult { ty, .. }
            | Expression::WorkGroupUniformLoadResult { ty }
            | Expression::SubgroupOperationResult { ty } => *ty = self.types[ty.index()],
            _ => {}
        }
    }

    fn block(&self, block: &mut Block) {
        for statement in block.iter_mut() {
            match statement {
                Statement::Block(b) => self.block(b),
                Statement::If { accept, reject, .. } => {
                    self.block(accept);
                    self.block(reject);
                }
                Statement::Switch { cases, .. } => {
                    for case in cases {
                        self.block(&mut case.body);
                    }
                }
                Statement::Loop {
                    body, continuing, ..
                } => {
                    self.block(body);
                    self.block(continuing);
                }
                Statement::Call { function, .. } => *function = self.functions[function.index()],
                _ => {}
            }
        }
    }
}
