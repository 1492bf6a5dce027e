// value.h (internal) — threshold values in rules: numbers, file parameters
// (resolved at load time) and robot parameters (resolved per embodiment).
#pragma once

#include <memory>
#include <string>

namespace afford::hierarchy {

struct Value {
  enum Kind { kNumber, kParam, kBinary } kind = kNumber;
  double number = 0;
  std::string param;  // robot parameter name (beta_*)
  char op = '+';
  std::shared_ptr<const Value> a, b;

  static std::shared_ptr<const Value> Number(double v) {
    auto p = std::make_shared<Value>();
    p->kind = kNumber;
    p->number = v;
    return p;
  }
  static std::shared_ptr<const Value> Param(std::string name) {
    auto p = std::make_shared<Value>();
    p->kind = kParam;
    p->param = std::move(name);
    return p;
  }
  static std::shared_ptr<const Value> Binary(char op, std::shared_ptr<const Value> x,
                                             std::shared_ptr<const Value> y) {
    if (x->kind == kNumber && y->kind == kNumber) {
      switch (op) {
        case '+': return Number(x->number + y->number);
        case '-': return Number(x->number - y->number);
        case '*': return Number(x->number * y->number);
        case '/': return Number(x->number / y->number);
      }
    }
    auto p = std::make_shared<Value>();
    p->kind = kBinary;
    p->op = op;
    p->a = std::move(x);
    p->b = std::move(y);
    return p;
  }
};

}  // namespace afford::hierarchy
