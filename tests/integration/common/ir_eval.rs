//! A small interpreter for the IR functions tpps generates: straight-line
//! f32 arithmetic, math functions, `Select` on a comparison, and `Compose`
//! into vectors and structs.
//! It evaluates the naga IR itself, not the WGSL printed from it.

use naga::{BinaryOperator, Expression, Function, Literal, MathFunction, Statement, UnaryOperator};

/// Evaluates `function` at `args`; the result flattened to its scalars.
pub fn eval_function(function: &Function, args: &[f32]) -> Vec<f32> {
    let mut values: Vec<Vec<f32>> = Vec::with_capacity(function.expressions.len());
    for (_, e) in function.expressions.iter() {
        let v = |h: naga::Handle<Expression>| values[h.index()].clone();
        let s = |h: naga::Handle<Expression>| values[h.index()][0];
        let value = match *e {
            Expression::Literal(Literal::F32(x)) => vec![x],
            Expression::FunctionArgument(i) => vec![args[i as usize]],
            Expression::Unary {
                op: UnaryOperator::Negate,
                expr,
            } => vec![-s(expr)],
            Expression::Binary { op, left, right } => {
                let (a, b) = (s(left), s(right));
                vec![match op {
                    BinaryOperator::Add => a + b,
                    BinaryOperator::Subtract => a - b,
                    BinaryOperator::Multiply => a * b,
                    BinaryOperator::Divide => a / b,
                    // Booleans as 1 and 0.
                    BinaryOperator::Less => f32::from(u8::from(a < b)),
                    other => panic!("unexpected operator {other:?}"),
                }]
            }
            Expression::Math { fun, arg, arg1, .. } => {
                let a = s(arg);
                let b = arg1.map(s);
                vec![match fun {
                    MathFunction::Sqrt => a.sqrt(),
                    MathFunction::Exp => a.exp(),
                    MathFunction::Log => a.ln(),
                    MathFunction::Sin => a.sin(),
                    MathFunction::Cos => a.cos(),
                    MathFunction::Tan => a.tan(),
                    MathFunction::Asin => a.asin(),
                    MathFunction::Acos => a.acos(),
                    MathFunction::Atan => a.atan(),
                    MathFunction::Abs => a.abs(),
                    MathFunction::Sign => tpps::expr::UnaryFn::Sign.apply(a as f64) as f32,
                    MathFunction::Atan2 => a.atan2(b.unwrap()),
                    MathFunction::Pow => a.powf(b.unwrap()),
                    other => panic!("unexpected math function {other:?}"),
                }]
            }
            Expression::Select {
                condition,
                accept,
                reject,
            } => v(if s(condition) != 0.0 { accept } else { reject }),
            Expression::Compose { ref components, .. } => {
                components.iter().flat_map(|&c| v(c)).collect()
            }
            ref other => panic!("unexpected expression {other:?}"),
        };
        values.push(value);
    }
    let mut result = None;
    for statement in function.body.iter() {
        match *statement {
            Statement::Emit(_) => {}
            Statement::Return { value: Some(h) } => result = Some(values[h.index()].clone()),
            ref other => panic!("unexpected statement {other:?}"),
        }
    }
    result.expect("the function returns")
}
