//! Edits of the skeleton's IR: the generated functions put in their
//! template's place, the dispatchers' template cases and calls repeated per
//! surface, and named constants given values from Rust. Every edit names
//! what it edits, and fails (an internal error) when the skeleton has no
//! such thing.

use naga::{
    ArraySize, Block, Expression, Function, Handle, Literal, Module, Scalar, ScalarKind, Span,
    Statement, SwitchCase, SwitchValue, Type, TypeInner,
};

/// The skeleton lacks what an edit expects: a compiler bug, reported as an
/// internal error.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub(crate) struct EditError(pub(crate) String);

/// A value for a skeleton constant, shaped as its type: numbers go into
/// the scalar kind the type has, struct fields are matched by name.
#[derive(Clone, Debug)]
pub enum Value {
    Number(f64),
    Vector(Vec<f64>),
    /// A matrix, by its columns.
    Columns(Vec<Vec<f64>>),
    Struct(Vec<(&'static str, Value)>),
    /// Its length replaces the skeleton's.
    Array(Vec<Value>),
}

/// The function named `name`.
pub(crate) fn find_function(module: &Module, name: &str) -> Result<Handle<Function>, EditError> {
    module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some(name))
        .map(|(h, _)| h)
        .ok_or_else(|| EditError(format!("the skeleton has no function `{name}`")))
}

/// Puts `functions` into the arena just before `at` (callees must precede
/// their callers), and points every call at the functions' new handles.
/// Returns the handles of the inserted functions, in order.
pub(crate) fn insert_functions(
    module: &mut Module,
    at: Handle<Function>,
    functions: Vec<Function>,
) -> Vec<Handle<Function>> {
    let old: Vec<_> = module.functions.drain().collect();
    let mut moved = Vec::with_capacity(old.len());
    let mut inserted = Vec::new();
    let mut functions = Some(functions);
    for (handle, function, span) in old {
        if handle == at {
            for f in functions.take().into_iter().flatten() {
                inserted.push(module.functions.append(f, span));
            }
        }
        moved.push(module.functions.append(function, span));
    }
    let remap = |h: &mut Handle<Function>| *h = moved[h.index()];
    let bodies = module
        .functions
        .iter_mut()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter_mut().map(|e| &mut e.function));
    for function in bodies {
        for (_, expression) in function.expressions.iter_mut() {
            if let Expression::CallResult(f) = expression {
                remap(f);
            }
        }
        visit_calls(&mut function.body, &mut |f| remap(f));
    }
    inserted
}

/// Calls `f` with the callee of every call in `block`, nested ones too.
fn visit_calls(block: &mut Block, f: &mut impl FnMut(&mut Handle<Function>)) {
    for statement in block.iter_mut() {
        match statement {
            Statement::Call { function, .. } => f(function),
            Statement::Block(b) => visit_calls(b, f),
            Statement::If { accept, reject, .. } => {
                visit_calls(accept, f);
                visit_calls(reject, f);
            }
            Statement::Switch { cases, .. } => {
                for case in cases {
                    visit_calls(&mut case.body, f);
                }
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                visit_calls(body, f);
                visit_calls(continuing, f);
            }
            _ => {}
        }
    }
}

/// Makes the one `switch` of the function `handle` (whose only case is the default,
/// returning the template's call) a case per callee: `(k, callee)` makes
/// `case k` call `callee`, the last one being the default.
pub(crate) fn dispatch(
    module: &mut Module,
    handle: Handle<Function>,
    callees: &[(u32, Handle<Function>)],
) -> Result<(), EditError> {
    let function = &mut module.functions[handle];
    let dispatcher = function.name.clone().unwrap_or_default();
    if callees.is_empty() {
        return Err(EditError(format!(
            "`{dispatcher}` has nothing to dispatch to"
        )));
    }
    let cases = template_cases(&mut function.body, &dispatcher)?;
    let template = cases[0].body.clone();
    let mut generated = Vec::with_capacity(callees.len());
    for (k, &(value, callee)) in callees.iter().enumerate() {
        let mut body = Block::new();
        let mut result = None;
        for statement in template.iter() {
            body.push(
                match statement {
                    Statement::Call {
                        arguments,
                        result: Some(template_result),
                        ..
                    } => {
                        // Every call result must be some call's: the
                        // template's becomes the first case's.
                        let r = match k {
                            0 => *template_result,
                            _ => function
                                .expressions
                                .append(Expression::CallResult(callee), Span::UNDEFINED),
                        };
                        function.expressions[r] = Expression::CallResult(callee);
                        result = Some(r);
                        Statement::Call {
                            function: callee,
                            arguments: arguments.clone(),
                            result: Some(r),
                        }
                    }
                    Statement::Return { value: Some(_) } => Statement::Return { value: result },
                    other => other.clone(),
                },
                Span::UNDEFINED,
            );
        }
        if result.is_none() {
            return Err(EditError(format!(
                "`{dispatcher}`'s template case calls nothing"
            )));
        }
        generated.push(SwitchCase {
            value: case_value(value, k + 1 == callees.len()),
            body,
            fall_through: false,
        });
    }
    *cases = generated;
    Ok(())
}

/// The cases of the one `switch` in `body` (of the function `name`), which
/// must be the template case alone.
fn template_cases<'a>(
    body: &'a mut Block,
    name: &str,
) -> Result<&'a mut Vec<SwitchCase>, EditError> {
    let Some(Statement::Switch { cases, .. }) = body
        .iter_mut()
        .find(|s| matches!(s, Statement::Switch { .. }))
    else {
        return Err(EditError(format!("`{name}` has no switch")));
    };
    if cases.len() != 1 {
        return Err(EditError(format!(
            "`{name}`'s switch is not one template case"
        )));
    }
    Ok(cases)
}

/// The value of a generated case for `value`: the last is the default,
/// which naga requires.
fn case_value(value: u32, last: bool) -> SwitchValue {
    match last {
        true => SwitchValue::Default,
        false => SwitchValue::U32(value),
    }
}

/// Repeats the one call of `function` to `callee` once per index in
/// `indices`, each with that index (a `u32` literal) in place of the
/// template's `0u` argument.
pub(crate) fn repeat_call(
    module: &mut Module,
    function: &str,
    callee: &str,
    indices: &[u32],
) -> Result<(), EditError> {
    let calls: Vec<(&str, u32)> = indices.iter().map(|&k| (callee, k)).collect();
    call_each(module, function, &[callee], &calls)
}

/// Replaces the template calls of `function`, one to each of `callees`
/// (each with a `0u` argument), by `calls` in their order, where the first
/// template was: each a call of its callee like that callee's template,
/// with its index (a `u32` literal) in place of the `0u`. A callee that
/// `calls` never names is called nowhere.
pub(crate) fn call_each(
    module: &mut Module,
    function: &str,
    callees: &[&str],
    calls: &[(&str, u32)],
) -> Result<(), EditError> {
    let handles = callees
        .iter()
        .map(|&name| find_function(module, name))
        .collect::<Result<Vec<_>, _>>()?;
    let handle = find_function(module, function)?;
    let f = &mut module.functions[handle];
    // Each callee's template: where it is, its arguments, its 0u's slot.
    let mut templates = Vec::with_capacity(handles.len());
    for (&name, &callee) in callees.iter().zip(&handles) {
        let (position, arguments) = f
            .body
            .iter()
            .enumerate()
            .find_map(|(k, s)| match s {
                Statement::Call {
                    function,
                    arguments,
                    result: None,
                } if *function == callee => Some((k, arguments.clone())),
                _ => None,
            })
            .ok_or_else(|| EditError(format!("`{function}` has no template call of `{name}`")))?;
        let slot = arguments
            .iter()
            .position(|&a| matches!(f.expressions[a], Expression::Literal(Literal::U32(0))))
            .ok_or_else(|| {
                EditError(format!(
                    "`{function}`'s template call of `{name}` has no 0u argument"
                ))
            })?;
        templates.push((position, arguments, slot));
    }
    let first = templates.iter().map(|t| t.0).min().unwrap_or(0);
    let span = f
        .body
        .span_iter()
        .nth(first)
        .map_or(Span::UNDEFINED, |(_, s)| *s);
    let mut generated = Block::with_capacity(calls.len());
    for &(name, k) in calls {
        let which = callees
            .iter()
            .position(|&c| c == name)
            .ok_or_else(|| EditError(format!("`{name}` is not a template call of `{function}`")))?;
        let (_, template, slot) = &templates[which];
        let mut arguments = template.clone();
        arguments[*slot] = f
            .expressions
            .append(Expression::Literal(Literal::U32(k)), span);
        generated.push(
            Statement::Call {
                function: handles[which],
                arguments,
                result: None,
            },
            span,
        );
    }
    // The templates go, the generated calls where the first was.
    let mut body = Block::with_capacity(f.body.len() + calls.len());
    let old = std::mem::take(&mut f.body);
    for (k, (statement, statement_span)) in old.span_into_iter().enumerate() {
        if k == first {
            body.append(&mut generated);
        }
        if !templates.iter().any(|t| t.0 == k) {
            body.push(statement, statement_span);
        }
    }
    f.body = body;
    Ok(())
}

/// Makes the one `switch` of `function` (whose only case is the default)
/// a case per value: `case k` returns `values[k]` (as a constant named
/// `{name}_{k}`), the last one being the default. A lookup by a varying
/// index that stays in registers, where indexing a constant array copies
/// it to memory first.
pub(crate) fn switch_on_values(
    module: &mut Module,
    function: &str,
    name: &str,
    values: &[Value],
) -> Result<(), EditError> {
    if values.is_empty() {
        return Err(EditError(format!("`{function}` has no value to switch on")));
    }
    let handle = find_function(module, function)?;
    let ty = module.functions[handle]
        .result
        .as_ref()
        .ok_or_else(|| EditError(format!("`{function}` returns nothing")))?
        .ty;
    let mut constants = Vec::with_capacity(values.len());
    for (k, value) in values.iter().enumerate() {
        let (ty, init) =
            build(module, ty, value).map_err(|e| EditError(format!("`{function}`: {e}")))?;
        let constant = naga::Constant {
            name: Some(format!("{name}_{k}")),
            ty,
            init,
        };
        constants.push(module.constants.append(constant, Span::UNDEFINED));
    }
    let f = &mut module.functions[handle];
    let cases = template_cases(&mut f.body, function)?;
    let count = constants.len();
    *cases = constants
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            let value = f
                .expressions
                .append(Expression::Constant(c), Span::UNDEFINED);
            SwitchCase {
                value: case_value(k as u32, k + 1 == count),
                body: Block::from_vec(vec![Statement::Return { value: Some(value) }]),
                fall_through: false,
            }
        })
        .collect();
    Ok(())
}

/// Gives the constant `name`, which must be the only one of that name,
/// the value `value` (an array constant takes the value's length).
pub(crate) fn set_constant(
    module: &mut Module,
    name: &str,
    value: &Value,
) -> Result<(), EditError> {
    let named: Vec<_> = module
        .constants
        .iter()
        .filter(|(_, c)| c.name.as_deref() == Some(name))
        .map(|(h, c)| (h, c.ty))
        .collect();
    let (handle, ty) = match named[..] {
        [one] => one,
        [] => return Err(EditError(format!("the skeleton has no constant `{name}`"))),
        _ => {
            return Err(EditError(format!(
                "the module holds the constant `{name}` twice"
            )))
        }
    };
    let (ty, init) = build(module, ty, value).map_err(|e| EditError(format!("`{name}`: {e}")))?;
    let constant = &mut module.constants[handle];
    constant.ty = ty;
    constant.init = init;
    Ok(())
}

/// Makes the storage buffer `name` a private array holding `value` from
/// the start, for a module that has no buffers bound (the standalone
/// shader): the code that reads it stays as it is.
pub(crate) fn bake_buffer(module: &mut Module, name: &str, value: &Value) -> Result<(), EditError> {
    let handle = module
        .global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some(name))
        .map(|(h, _)| h)
        .ok_or_else(|| EditError(format!("the skeleton has no global `{name}`")))?;
    let ty = module.global_variables[handle].ty;
    let (ty, init) = build(module, ty, value).map_err(|e| EditError(format!("`{name}`: {e}")))?;
    let global = &mut module.global_variables[handle];
    global.space = naga::AddressSpace::Private;
    global.binding = None;
    global.ty = ty;
    global.init = Some(init);
    Ok(())
}

/// The global expression of `value` as type `ty`, and that type (an
/// array's resized to the value's length).
fn build(
    module: &mut Module,
    ty: Handle<Type>,
    value: &Value,
) -> Result<(Handle<Type>, Handle<Expression>), EditError> {
    let inner = module.types[ty].inner.clone();
    let append =
        |module: &mut Module, e: Expression| module.global_expressions.append(e, Span::UNDEFINED);
    match (&inner, value) {
        (TypeInner::Scalar(scalar), Value::Number(x)) => Ok((
            ty,
            append(module, Expression::Literal(literal(*scalar, *x)?)),
        )),
        (TypeInner::Vector { size, scalar }, Value::Vector(xs)) => {
            if xs.len() != *size as usize {
                return Err(EditError(format!(
                    "{} components for a vector of {}",
                    xs.len(),
                    *size as u8
                )));
            }
            let mut components = Vec::with_capacity(xs.len());
            for &x in xs {
                components.push(append(module, Expression::Literal(literal(*scalar, x)?)));
            }
            Ok((ty, append(module, Expression::Compose { ty, components })))
        }
        (
            TypeInner::Matrix {
                columns,
                rows,
                scalar,
            },
            Value::Columns(cs),
        ) => {
            if cs.len() != *columns as usize {
                return Err(EditError(format!(
                    "{} columns for a matrix of {}",
                    cs.len(),
                    *columns as u8
                )));
            }
            let column = module.types.insert(
                Type {
                    name: None,
                    inner: TypeInner::Vector {
                        size: *rows,
                        scalar: *scalar,
                    },
                },
                Span::UNDEFINED,
            );
            let mut components = Vec::with_capacity(cs.len());
            for c in cs {
                components.push(build(module, column, &Value::Vector(c.clone()))?.1);
            }
            Ok((ty, append(module, Expression::Compose { ty, components })))
        }
        (TypeInner::Struct { members, .. }, Value::Struct(fields)) => {
            for (field, _) in fields {
                if !members.iter().any(|m| m.name.as_deref() == Some(field)) {
                    return Err(EditError(format!("the struct has no field `{field}`")));
                }
            }
            let mut components = Vec::with_capacity(members.len());
            for member in members {
                let name = member.name.as_deref().unwrap_or_default();
                let (_, field) = fields
                    .iter()
                    .find(|(f, _)| *f == name)
                    .ok_or_else(|| EditError(format!("no value for the field `{name}`")))?;
                components.push(build(module, member.ty, field)?.1);
            }
            Ok((ty, append(module, Expression::Compose { ty, components })))
        }
        (TypeInner::Array { base, stride, .. }, Value::Array(items)) => {
            let length = std::num::NonZeroU32::new(items.len() as u32)
                .ok_or_else(|| EditError("an empty array".to_string()))?;
            let resized = module.types.insert(
                Type {
                    name: None,
                    inner: TypeInner::Array {
                        base: *base,
                        size: ArraySize::Constant(length),
                        stride: *stride,
                    },
                },
                Span::UNDEFINED,
            );
            let mut components = Vec::with_capacity(items.len());
            for item in items {
                components.push(build(module, *base, item)?.1);
            }
            let compose = Expression::Compose {
                ty: resized,
                components,
            };
            Ok((resized, append(module, compose)))
        }
        _ => Err(EditError(format!(
            "a value of the wrong shape for {inner:?}"
        ))),
    }
}

/// `x` as a literal of `scalar`'s kind.
fn literal(scalar: Scalar, x: f64) -> Result<Literal, EditError> {
    let integer = |lo: f64, hi: f64| {
        (x.fract() == 0.0 && x >= lo && x <= hi)
            .then_some(x)
            .ok_or_else(|| EditError(format!("{x} is not an integer of the constant's type")))
    };
    match (scalar.kind, scalar.width) {
        (ScalarKind::Float, 4) => Ok(Literal::F32(x as f32)),
        (ScalarKind::Uint, 4) => Ok(Literal::U32(integer(0.0, u32::MAX as f64)? as u32)),
        (ScalarKind::Sint, 4) => Ok(Literal::I32(
            integer(i32::MIN as f64, i32::MAX as f64)? as i32
        )),
        _ => Err(EditError(format!("no literal of {scalar:?}"))),
    }
}
