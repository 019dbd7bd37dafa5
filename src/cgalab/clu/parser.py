"""A recursive-descent parser for CLUScript with CLUCalc's precedence table (thesis sec. 2.13.1).

Precedence, loosest first (all binary operators are left-associative except ``^^``):

=====  ==========================  =========================================
level  operators                   meaning
=====  ==========================  =========================================
1      ``||``                      or
2      ``&&``                      and
3      ``== != < > <= >=``         comparisons (of scalars)
4      ``+ -``                     sum, difference
5      ``* / %``                   geometric product, division, modulo
6      ``.``                       inner product (Hestenes)
7      ``^``                       outer product
8      unary ``- + * ~ !``         negation, dual, reverse, inverse
9      ``^^``                      power (right-associative)
=====  ==========================  =========================================

so ``a^b.c`` is ``(a^b).c``, ``e1.einf^e1`` is ``e1.(einf^e1)`` (both are -einf), ``a.b*c`` is ``(a.b)*c``
and ``*a^b`` is ``(*a)^b``. Statements end with ``;``
(optional before a closing ``}``); ``:`` before a statement draws it, ``?`` prints it;
``Name = { ... }`` defines a macro whose value is its last expression.
"""

from __future__ import annotations

from typing import Any

from cgalab.clu import syntax as s
from cgalab.clu.errors import ScriptError
from cgalab.clu.lexer import Token, tokenize
from cgalab.clu.limits import PACE, Budget

BINARY = {"||": 1, "&&": 2, "==": 3, "!=": 3, "<": 3, ">": 3, "<=": 3, ">=": 3, "+": 4, "-": 4, "*": 5, "/": 5,
          "%": 5, ".": 6, "^": 7}
UNARY = ("-", "+", "*", "~", "!")
UNARY_LEVEL = 8
POWER = "^^"
#: the depth of the syntax tree beyond which a script is refused, so that no walk over the tree (running,
#: compiling, printing names) overflows Python's stack. Every level of the tree counts: blocks, unary operators,
#: each operand of a chain ``a + b + c`` (a left-deep tree) and each ``else if``; a parenthesis counts twice (the
#: parser needs twice the stack for it), so 100 nested parentheses are the most.
MAX_DEPTH = 200


class Parser:
    def __init__(self, source: str, budget: Budget | None = None):
        self.budget = budget
        self.tokens = tokenize(source, budget)
        self.position = 0
        self.look = PACE if budget is not None else len(self.tokens) + 1
        self.depth = 0

    # -------------------------------------------------------------------------------------------- plumbing
    @property
    def token(self) -> Token:
        return self.tokens[self.position]

    def _advance(self) -> Token:
        token = self.tokens[self.position]
        if token.kind != "end":
            self.position += 1
        if self.position >= self.look:  # now and then: is the request's deadline past?
            self.budget.check(token.line, token.column)
            self.look = self.position + PACE
        return token

    def _at(self, text: str) -> bool:
        return self.token.kind in ("op", "keyword") and self.token.text == text

    def _expect(self, text: str, after: str = "") -> Token:
        if not self._at(text):
            found = "the end of the script" if self.token.kind == "end" else repr(self.token.text)
            raise self._error(f"expected {text!r}{after}, found {found}")
        return self._advance()

    def _error(self, message: str, token: Token | None = None) -> ScriptError:
        token = token or self.token
        return ScriptError(message, token.line, token.column)

    def _nested(self, token: Token | None = None) -> None:
        """One level deeper in the tree (at ``token``, else the current one); refused beyond MAX_DEPTH."""
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self._error(f"the script nests deeper than {MAX_DEPTH} levels (split the expression or the "
                              "chain of else-ifs)", token)

    # -------------------------------------------------------------------------------------------- statements
    def program(self) -> tuple[Any, ...]:
        statements = []
        while self.token.kind != "end":
            statement = self.statement(in_block=False)
            if statement is not None:
                statements.append(statement)
        return tuple(statements)

    def block(self) -> tuple[Any, ...]:
        self._expect("{")
        self._nested()
        statements = []
        while not self._at("}"):
            if self.token.kind == "end":
                raise self._error("expected '}' to close the block, found the end of the script")
            statement = self.statement(in_block=True)
            if statement is not None:
                statements.append(statement)
        self._advance()
        self.depth -= 1
        return tuple(statements)

    def _end_of_statement(self, in_block: bool) -> None:
        if in_block and self._at("}"):
            return  # the last statement of a block: its value is the block's value
        self._expect(";", " at the end of the statement")

    def statement(self, in_block: bool) -> Any:
        token = self.token
        if self._at(";"):
            self._advance()
            return None
        if self._at("if"):
            return self._if()
        if self._at("loop"):
            self._advance()
            return s.Loop(token.line, token.column, self.block())
        if self._at("break"):
            self._advance()
            self._end_of_statement(in_block)
            return s.Break(token.line, token.column)
        if self._at(":") or self._at("?"):
            mode = self._advance().text
            inner = self._simple()
            if isinstance(inner, s.MacroDefinition):
                raise self._error("a macro definition cannot be drawn or printed", token)
            self._end_of_statement(in_block)
            return s.Show(token.line, token.column, mode, inner)
        statement = self._simple()
        if not isinstance(statement, s.MacroDefinition):
            self._end_of_statement(in_block)
        return statement

    def _if(self) -> s.If:
        token = self._advance()
        self._nested(token)  # an else-if is an if inside the else: one level per link of the chain
        self._expect("(", " after 'if'")
        condition = self.expression()
        self._expect(")", " after the condition")
        then = self.block()
        otherwise: tuple[Any, ...] = ()
        if self._at("else"):
            self._advance()
            otherwise = (self._if(),) if self._at("if") else self.block()
        self.depth -= 1
        return s.If(token.line, token.column, condition, then, otherwise)

    def _simple(self) -> Any:
        """An assignment ``name = value``, ``::name = value``, a macro definition, or an expression."""
        token = self.token
        is_global = False
        if self._at("::") and self.tokens[self.position + 1].kind == "name" and \
                self.tokens[self.position + 2].text == "=":
            self._advance()
            is_global = True
        if self.token.kind == "name" and self.tokens[self.position + 1].text == "=" \
                and self.tokens[self.position + 1].kind == "op":
            name = self._advance()
            self._advance()
            if self._at("{"):
                if is_global:
                    raise self._error("a macro is defined without '::'", token)
                return s.MacroDefinition(name.line, name.column, name.text, self.block())
            return s.Assign(token.line, token.column, name.text, self.expression(), is_global)
        return s.ExpressionStatement(token.line, token.column, self.expression())

    # -------------------------------------------------------------------------------------------- expressions
    def expression(self, level: int = 1) -> Any:
        self._nested()
        entered = self.depth
        left = self._unary() if level <= UNARY_LEVEL else self._power()
        while self.token.kind == "op" and BINARY.get(self.token.text, 0) >= level:
            op = self._advance()
            self._nested(op)  # left-associative: each operator puts the chain so far one level deeper
            right = self.expression(BINARY[op.text] + 1)
            left = s.Binary(op.line, op.column, op.text, left, right)
        self.depth = entered - 1
        return left

    def _unary(self) -> Any:
        if self.token.kind == "op" and self.token.text in UNARY:
            op = self._advance()
            self._nested()
            operand = self._unary()
            self.depth -= 1
            return s.Unary(op.line, op.column, op.text, operand)
        return self._power()

    def _power(self) -> Any:
        base = self._postfix()
        if self._at(POWER):
            op = self._advance()
            self._nested(op)
            exponent = self._unary()  # right-associative: a^^b^^c = a^^(b^^c); a^^-1 allowed
            self.depth -= 1
            return s.Binary(op.line, op.column, POWER, base, exponent)
        return base

    def _postfix(self) -> Any:
        token = self.token
        node = self._primary()
        if isinstance(node, s.Name) and not node.is_global and self._at("("):
            self._advance()
            arguments = self._expressions(")", " to close the argument list")
            return s.Call(token.line, token.column, node.name, arguments)
        return node

    def _expressions(self, close: str, after: str) -> tuple[Any, ...]:
        """Comma-separated expressions up to ``close`` (consumed): arguments, list items."""
        items = []
        if not self._at(close):
            items.append(self.expression())
            while self._at(","):
                self._advance()
                items.append(self.expression())
        self._expect(close, after)
        return tuple(items)

    def _primary(self) -> Any:
        token = self.token
        if token.kind == "number":
            self._advance()
            return s.Number(token.line, token.column, float(token.text), len(token.text))
        if token.kind == "string":
            self._advance()
            return s.String(token.line, token.column, token.text)
        if token.kind == "name":
            self._advance()
            return s.Name(token.line, token.column, token.text)
        if self._at("::"):
            self._advance()
            if self.token.kind != "name":
                raise self._error("expected a variable name after '::'")
            name = self._advance()
            return s.Name(token.line, token.column, name.text, is_global=True)
        if self._at("("):
            self._advance()
            self._nested(token)
            inner = self.expression()
            self._expect(")", " to close the parenthesis")
            self.depth -= 1
            return inner
        if self._at("["):
            self._advance()
            return s.ListLiteral(token.line, token.column, self._expressions("]", " to close the list"))
        if token.kind == "end":
            raise self._error("expected an expression, found the end of the script")
        raise self._error(f"expected an expression, found {token.text!r}")


def parse(source: str, budget: Budget | None = None) -> tuple[Any, ...]:
    """The statements of a script, or a :class:`ScriptError` with the line and column of the problem; ``budget``
    (:class:`~cgalab.clu.limits.Budget`) bounds the time that reading it may take."""
    parser = None
    try:
        parser = Parser(source, budget)
        return parser.program()
    except ScriptError as error:
        raise error.located(source) from None
    except RecursionError:  # parentheses in parentheses ... a few hundred deep: Python's stack is the limit
        token = parser.token if parser is not None else None
        raise ScriptError("the script nests too deeply (parentheses within parentheses?)",
                          getattr(token, "line", 0), getattr(token, "column", 0)).located(source) from None
