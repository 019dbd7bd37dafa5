"""A recursive-descent parser for CLUScript with CLUCalc 4.3's precedence table (thesis sec. 2.13.1).

The operators, their levels and grouping are :data:`cgalab.clu.operators.TABLE` (CLUCalc's ``ParseBase.h``; lower
levels bind tighter): ``-2^^2`` is ``(-2)^^2``, ``2*3 % 4`` is ``2*(3 % 4)``, ``a^b.c`` is ``(a^b).c``,
``!!a == b`` is ``!!(a == b)``, and ``a = b = 0`` assigns right to left. A prefix operator takes the operand of
its own level (``*a^b`` is ``(*a)^b``).

Statements end with ``;`` (optional before a closing ``}`` and after one); ``:`` before a statement draws it,
``?`` prints it, and several of them in one statement run from the last to the first (``:X = e :Red;`` sets
the colour, then draws X). ``Name = { ... }`` defines a macro whose value is its last expression; ``if (c)`` and
``else`` take a block or one statement, ``loop`` a block or one statement.

CLUCalc ends a statement only at ``;`` or ``}``, never at a line's end, and runs it as a stack machine, so values
written side by side without an operator between are separate values (:class:`~cgalab.clu.syntax.Juxtaposed`):
in a list or an argument list each is an entry of its own (``[[1] [2]]`` is ``[[1], [2]]``); elsewhere the
operators take the values on top of the stack (:class:`~cgalab.clu.syntax.Stacked`): ``?"text"`` followed by
``DefVarsE3();`` runs both and prints the text, ``x = a b`` assigns b to a, and ``_u = _P[1]`` (no indexing with
``[]`` in CLUCalc) assigns [1] to _P.

The GAALOP dialect (``dialect="gaalop"``) also ends a statement at the end of its line where the ``;`` is
missing, and reads ``!x = e;`` as ``x = e;`` (GAALOP's mark of a value it computes in full; not an output).
"""

from __future__ import annotations

from typing import Any

from cgalab.clu import syntax as s
from cgalab.clu.errors import ScriptError
from cgalab.clu.includes import Includes
from cgalab.clu.lexer import Kind, Token, tokenize
from cgalab.clu.limits import PACE, Budget
from cgalab.clu.operators import ASSIGNING, BINARY, PREFIX, RIGHT_TO_LEFT

#: the loosest level of an expression: everything but the draw and print prefixes
EXPRESSION = max(BINARY.values())
#: the depth of the syntax tree beyond which a script is refused, so that no walk over the tree (running,
#: compiling, printing names) overflows Python's stack. Every level of the tree counts: blocks, unary operators,
#: each operand of a chain ``a + b + c`` (a left-deep tree) and each ``else if``; a parenthesis counts twice (the
#: parser needs twice the stack for it), so 100 nested parentheses are the most.
MAX_DEPTH = 200
DIALECTS = ("clucalc", "gaalop")


class Parser:
    def __init__(
        self, source: str, budget: Budget | None = None, dialect: str = "clucalc", includes: Includes | None = None
    ):
        if dialect not in DIALECTS:
            raise ScriptError(f"unknown dialect {dialect!r}: one of {', '.join(DIALECTS)}")
        self.gaalop = dialect == "gaalop"
        self.budget = budget
        self.tokens = tokenize(source, budget, None if self.gaalop else includes)
        self.position = 0
        self.look = PACE if budget is not None else len(self.tokens) + 1
        self.depth = 0
        self.juxtaposed = False  # whether the expression being read has values side by side

    # -------------------------------------------------------------------------------------------- plumbing
    @property
    def token(self) -> Token:
        return self.tokens[self.position]

    def _advance(self) -> Token:
        token = self.tokens[self.position]
        if token.kind != Kind.END:
            self.position += 1
        if self.position >= self.look and self.budget is not None:  # now and then: is the deadline past?
            self.budget.check(token.line, token.column)
            self.look = self.position + PACE
        return token

    def _at(self, text: str) -> bool:
        return self.token.kind in (Kind.OP, Kind.KEYWORD) and self.token.text == text

    def _expect(self, text: str, after: str = "") -> Token:
        if not self._at(text):
            found = "the end of the script" if self.token.kind == Kind.END else repr(self.token.text)
            raise self._error(f"expected {text!r}{after}, found {found}")
        return self._advance()

    def _error(self, message: str, token: Token | None = None) -> ScriptError:
        token = token or self.token
        if token.origin:
            message = f'in the included "{token.origin}": {message}'
        return ScriptError(message, token.line, token.column)

    def _nested(self, token: Token | None = None) -> None:
        """One level deeper in the tree (at ``token``, else the current one); refused beyond MAX_DEPTH."""
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self._error(
                f"the script nests deeper than {MAX_DEPTH} levels (split the expression or the chain of else-ifs)",
                token,
            )

    # -------------------------------------------------------------------------------------------- statements
    def program(self) -> tuple[Any, ...]:
        statements = []
        while self.token.kind != Kind.END:
            statement = self.statement(in_block=False)
            if statement is not None:
                statements.append(statement)
        return tuple(statements)

    def block(self) -> tuple[Any, ...]:
        self._expect("{")
        self._nested()
        statements = []
        while not self._at("}"):
            if self.token.kind == Kind.END:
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
        previous = self.tokens[self.position - 1] if self.position else None
        if self._after_brace():
            return  # after a macro or block as a value: the line ends with its brace
        if self.gaalop and (self.token.kind == Kind.END or (previous is not None and self.token.line > previous.line)):
            return  # GAALOP: the end of a line (or of the script) ends a statement
        self._expect(";", " at the end of the statement")

    def _new_line(self) -> bool:
        """GAALOP: whether this token starts a new line (where a statement without ``;`` ends)."""
        previous = self.tokens[self.position - 1] if self.position else None
        return self.gaalop and previous is not None and self.token.line > previous.line

    def _after_brace(self) -> bool:
        """Whether the last token was a ``}`` (which ends a line in CLUCalc, as ``;`` does)."""
        previous = self.tokens[self.position - 1] if self.position else None
        return previous is not None and previous.kind == Kind.OP and previous.text == "}"

    def statement(self, in_block: bool) -> Any:
        token = self.token
        if self._at(";"):
            self._advance()
            return None
        if self._at("if"):
            return self._if(in_block)
        if self._at("loop"):
            self._advance()
            return s.Loop(token.line, token.column, self._body(in_block))
        if self._at("break"):
            self._advance()
            self._end_of_statement(in_block)
            return s.Break(token.line, token.column)
        parts = [self._part()]
        while (self._at(":") or self._at("?")) and not self._after_brace() and not self._new_line():
            parts.append(self._part())
        if isinstance(parts[-1], s.MacroDefinition):
            if len(parts) > 1:
                raise self._error("a macro definition cannot be drawn or printed", token)
            return parts[0]
        self._end_of_statement(in_block)
        return parts[0] if len(parts) == 1 else s.Sequence(token.line, token.column, tuple(parts))

    def _part(self) -> Any:
        """One statement of a sequence: ``:`` or ``?`` and a statement, or a statement."""
        token = self.token
        if (
            self.gaalop
            and self._at("!")
            and self.tokens[self.position + 1].kind == Kind.NAME
            and self.tokens[self.position + 2].text == "="
        ):
            self._advance()  # GAALOP's !x = e: x is computed in full (its "onlyEvaluate"), not an output
            return self._simple()
        if self._at(":") or self._at("?"):
            mode = self.token.text
            self._advance()
            inner = self._simple()
            if isinstance(inner, s.MacroDefinition):
                raise self._error("a macro definition cannot be drawn or printed", token)
            return s.Show(token.line, token.column, mode, inner)
        return self._simple()

    def _body(self, in_block: bool) -> tuple[Any, ...]:
        """The body of an ``if``, ``else`` or ``loop``: a block, or one statement."""
        if self._at("{"):
            return self.block()
        self._nested()
        statement = self.statement(in_block)
        self.depth -= 1
        return () if statement is None else (statement,)

    def _if(self, in_block: bool) -> s.If:
        token = self._advance()
        self._nested(token)  # an else-if is an if inside the else: one level per link of the chain
        self._expect("(", " after 'if'")
        condition = self._whole()
        self._expect(")", " after the condition")
        then = self._body(in_block)
        otherwise: tuple[Any, ...] = ()
        if self._at("else"):
            self._advance()
            otherwise = (self._if(in_block),) if self._at("if") else self._body(in_block)
        self.depth -= 1
        return s.If(token.line, token.column, condition, then, otherwise)

    def _simple(self) -> Any:
        """An assignment ``name = value`` or ``::name = value``, a macro definition ``Name = { ... }``, or an
        expression (which may assign entries, ``L(2) = v``, or chain, ``a = b = 0``)."""
        token = self.token
        expression = self._whole()
        if isinstance(expression, s.Store) and expression.op == "=" and isinstance(expression.target, s.Name):
            target = expression.target
            if isinstance(expression.value, s.MacroLiteral):
                if target.is_global:
                    raise self._error("a macro is defined without '::'", token)
                return s.MacroDefinition(target.line, target.column, target.name, expression.value.body)
            return s.Assign(token.line, token.column, target.name, expression.value, target.is_global)
        return s.ExpressionStatement(token.line, token.column, expression)

    # -------------------------------------------------------------------------------------------- expressions
    def expression(self, limit: int = EXPRESSION, juxtapose: bool = True) -> Any:
        """An expression whose operators all have a level up to ``limit`` (:mod:`cgalab.clu.operators`); where a
        value follows it without an operator between, a :class:`~cgalab.clu.syntax.Juxtaposed` of the two (and
        of any further ones), each read up to ``limit`` (CLUCalc appends such an operand to the same code list,
        so the operators after it apply to it)."""
        self._nested()
        entered = self.depth
        left = self._prefix(limit)
        while self.token.kind == Kind.OP and BINARY.get(self.token.text, limit + 1) <= limit:
            op = self._advance()
            level = BINARY[op.text]
            self._nested(op)  # left-associative: each operator puts the chain so far one level deeper
            right = self.expression(level if level in RIGHT_TO_LEFT else level - 1)
            if op.text in ASSIGNING:
                self._place(left, op)
                left = s.Store(op.line, op.column, op.text, left, right)
            else:
                left = s.Binary(op.line, op.column, op.text, left, right)
        if juxtapose and self._juxtaposes():
            items = [left]
            while self._juxtaposes():
                items.append(self.expression(limit, juxtapose=False))
            left = s.Juxtaposed(left.line, left.column, tuple(items))
            self.juxtaposed = True
        self.depth = entered - 1
        return left

    def _juxtaposes(self) -> bool:
        """Whether a value starts here right after one (CLUCalc: no ``;`` ends a statement at a line's end, so
        ``[a] [b]`` or ``?"text"`` followed by ``DefVarsE3();`` are values side by side). Not after a ``}``, which
        ends a line as ``;`` does, nor in the GAALOP dialect, whose statements end at their line's end."""
        token = self.token
        if self.gaalop or self._after_brace():
            return False
        return token.kind in (Kind.NUMBER, Kind.STRING, Kind.NAME) or (
            token.kind == Kind.OP and token.text in ("[", "::")
        )

    def _whole(self) -> Any:
        """One whole expression (a statement's, an item of a list or of an argument list, a condition) as the
        interpreter runs it: wrapped in a :class:`~cgalab.clu.syntax.Stacked` where juxtaposed values sit under
        its operators."""
        saved, self.juxtaposed = self.juxtaposed, False
        expression = self.expression()
        found, self.juxtaposed = self.juxtaposed, saved
        return _stacked(expression) if found else expression

    def _place(self, node: Any, op: Token) -> None:
        """That ``node`` can be assigned to: a variable, an entry ``L(2)``, or a list of those."""
        if isinstance(node, (s.Name, s.Call, s.Index)):
            return
        if isinstance(node, s.ListLiteral) and op.text == "=":
            for item in node.items:
                self._place(item, op)
            return
        raise self._error(
            f"the left side of {op.text!r} must be a variable, an entry such as L(2), or a list of them", op
        )

    def _prefix(self, limit: int) -> Any:
        if self.token.kind == Kind.OP and self.token.text in PREFIX:
            op = self._advance()
            operand = self.expression(min(PREFIX[op.text], limit))  # (one level deeper: the expression's)
            return s.Unary(op.line, op.column, op.text, operand)
        return self._postfix()

    def _postfix(self) -> Any:
        token = self.token
        node = self._primary()
        if isinstance(node, s.Name) and self._at("("):
            self._advance()
            arguments = self._expressions(")", " to close the argument list")
            node = s.Call(token.line, token.column, node.name, arguments, node.is_global)
        while self._at("(") and self._adjacent():  # L(2)(1), _P(1)("key"), [1, 2](2)
            opening = self._advance()
            self._nested(opening)
            arguments = self._expressions(")", " to close the argument list")
            node = s.Index(opening.line, opening.column, node, arguments)
        return node

    def _adjacent(self) -> bool:
        """Whether the ``(`` here follows a ``)`` or ``]`` with nothing between (CLUCalc's rule for a call)."""
        previous = self.tokens[self.position - 1]
        if previous.kind == Kind.STRING:  # "Hello"("l")
            return previous.line == self.token.line and previous.column + previous.length == self.token.column
        return (
            previous.kind == Kind.OP
            and previous.text in (")", "]")
            and previous.line == self.token.line
            and previous.column + 1 == self.token.column
        )

    def _expressions(self, close: str, after: str) -> tuple[Any, ...]:
        """Comma-separated expressions up to ``close`` (consumed): arguments, list items. Values side by side
        in one of them are entries of their own (CLUCalc's ``CCodeCreateVarList`` takes every value its brackets
        pushed): ``[[1] [2], [3]]`` has three entries; an empty item pushes nothing, ``[1, 2,]`` has two."""
        items: list[Any] = []
        while not self._at(close):
            if not self._at(","):  # an empty item (``[a, b,]``) adds nothing, as in CLUCalc
                self._item(items)
                if not self._at(","):
                    break
            self._advance()
        self._expect(close, after)
        return tuple(items)

    def _item(self, items: list[Any]) -> None:
        item = self._whole()
        if isinstance(item, s.Stacked) and isinstance(item.expression, s.Juxtaposed):
            items.extend(_stacked(part) for part in item.expression.items)
        else:
            items.append(item)

    def _primary(self) -> Any:
        token = self.token
        if token.kind == Kind.NUMBER:
            self._advance()
            return s.Number(token.line, token.column, float(token.text), len(token.text))
        if token.kind == Kind.STRING:
            self._advance()
            return s.String(token.line, token.column, token.text)
        if token.kind == Kind.NAME:
            self._advance()
            return s.Name(token.line, token.column, token.text)
        if self._at("::"):
            self._advance()
            if self.token.kind != Kind.NAME:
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
        if self._at("{"):
            return s.MacroLiteral(token.line, token.column, self.block())
        if token.kind == Kind.END:
            raise self._error("expected an expression, found the end of the script")
        raise self._error(f"expected an expression, found {token.text!r}")


def _stacked(node: Any) -> Any:
    """``node``, or a :class:`~cgalab.clu.syntax.Stacked` of it where it stands for several stack values."""
    return s.Stacked(node.line, node.column, node) if s.spreads(node) else node


def parse(
    source: str, budget: Budget | None = None, dialect: str = "clucalc", folder: str | None = None
) -> tuple[Any, ...]:
    """The statements of a script, or a :class:`ScriptError` with the line and column of the problem; ``budget``
    (:class:`~cgalab.clu.limits.Budget`) bounds the time that reading it may take; ``dialect`` is "clucalc",
    "gaalop" or "auto" (:func:`cgalab.clu.dialects.detect`); ``folder`` is the script's folder, the only place
    that ``//# include "name"`` reads from (None: an include is an error, :mod:`cgalab.clu.includes`)."""
    from cgalab.clu import dialects

    parser = None
    try:
        dialect = dialects.resolve(source, dialect)
        parser = Parser(dialects.prepare(source, dialect), budget, dialect, Includes(folder))
        return parser.program()
    except ScriptError as error:
        raise error.located(source) from None
    except RecursionError:  # parentheses in parentheses ... a few hundred deep: Python's stack is the limit
        token = parser.token if parser is not None else None
        raise ScriptError(
            "the script nests too deeply (parentheses within parentheses?)",
            getattr(token, "line", 0),
            getattr(token, "column", 0),
        ).located(source) from None
