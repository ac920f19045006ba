"""A knowledge base on a SPARQL 1.1 server, through urllib.

`--kb http://HOST:PORT/...` names the server; the URL's path says which
endpoint names it has (`endpoints_for`):

- no path (`http://127.0.0.1:7878`): Oxigraph's `oxigraph serve`, with
  `/query`, `/update` and `/store`;
- a path (`http://host:3030/robots`): an Apache Jena Fuseki dataset, with
  `/robots/query`, `/robots/update` and `/robots/data`.

Queries go by the SPARQL 1.1 Protocol (POST `application/sparql-query`,
JSON results read with pyoxigraph), updates likewise (POST
`application/sparql-update`, one request each: the server applies it as one
transaction), and an entry's graph comes by the Graph Store HTTP Protocol
(GET `?graph=IRI`, N-Triples). Nothing else: any server speaking both
protocols works with `Endpoints` of its own.

Every request has a timeout (`--kb-timeout`); a server that is down, slow
or refuses is KBError E0802 naming the URL and the reason. Credentials come
from `RECOMPILE_KB_USER` / `RECOMPILE_KB_PASSWORD`, else `~/.netrc` (the
URL's host), sent as HTTP Basic; a URL carrying `user:password@` is
refused, so a password is never on a command line, and no message prints one.
"""
from __future__ import annotations

import base64
import netrc
import os
import socket
import urllib.error
import urllib.request
from dataclasses import dataclass
from urllib.parse import quote, urlsplit

import pyoxigraph

from .store import KBError, KnowledgeBase
from .terms import python_value

USER_VARIABLE, PASSWORD_VARIABLE = "RECOMPILE_KB_USER", "RECOMPILE_KB_PASSWORD"


@dataclass(frozen=True)
class Endpoints:
    query: str
    update: str
    store: str  # the Graph Store HTTP Protocol endpoint


def endpoints_for(url: str) -> Endpoints:
    """The endpoints of the server at `url` (see the module docstring);
    KBError E0802 for a URL that is no plain http(s) base."""
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        scheme = f" ({parts.scheme}:// is not one)" if parts.scheme not in ("http", "https") else ""
        raise KBError("E0802", f"a knowledge base is a folder or a server's http:// or https:// URL{scheme}",
                      shown(url))
    if parts.username is not None or parts.password is not None:
        raise KBError("E0802", f"credentials do not go in the URL (it shows in process lists and logs): set "
                      f"{USER_VARIABLE} and {PASSWORD_VARIABLE}, or use ~/.netrc", shown(url))
    if parts.query or parts.fragment:
        raise KBError("E0802", "the knowledge base URL is the server's base, without ?query or #fragment", shown(url))
    base = url.rstrip("/")
    if parts.path.strip("/"):
        return Endpoints(base + "/query", base + "/update", base + "/data")
    return Endpoints(base + "/query", base + "/update", base + "/store")


def shown(url: str) -> str:
    """`url` as messages show it: never with credentials."""
    parts = urlsplit(url)
    if parts.username is None and parts.password is None:
        return url
    host = parts.hostname or ""
    if parts.port:
        host += f":{parts.port}"
    return parts._replace(netloc=host).geturl()


def credentials(url: str) -> tuple[str, str] | None:
    """(user, password) for `url`'s server, from the environment or ~/.netrc."""
    user, password = os.environ.get(USER_VARIABLE), os.environ.get(PASSWORD_VARIABLE)
    if user is not None:
        return user, password or ""
    try:
        found = netrc.netrc().authenticators(urlsplit(url).hostname or "")
    except (OSError, netrc.NetrcParseError):
        return None  # no ~/.netrc (or an unreadable one): no credentials
    if found is None:
        return None
    login, _account, secret = found
    return login or "", secret or ""


class RemoteKB(KnowledgeBase):
    def __init__(self, url: str, timeout: float = 10.0, endpoints: Endpoints | None = None):
        self.endpoints = endpoints or endpoints_for(url)
        self.location = shown(url).rstrip("/")
        self.timeout = timeout
        self._headers = {"User-Agent": "recompile-kb"}
        auth = credentials(url)
        if auth is not None:
            token = base64.b64encode(f"{auth[0]}:{auth[1]}".encode("utf-8")).decode("ascii")
            self._headers["Authorization"] = "Basic " + token
        # No proxy for a server on this machine; elsewhere the environment's proxies apply.
        handlers = [urllib.request.ProxyHandler({})] if urlsplit(url).hostname in ("127.0.0.1", "localhost", "::1") else []
        self._opener = urllib.request.build_opener(*handlers)

    def _request(self, url: str, body: bytes | None, content_type: str | None, accept: str,
                 missing: bytes | None = None) -> bytes:
        """The answer's body; `missing`: what a 404 means (else an error)."""
        headers = dict(self._headers, Accept=accept)
        if content_type:
            headers["Content-Type"] = content_type
        request = urllib.request.Request(url, data=body, headers=headers, method="POST" if body is not None else "GET")
        try:
            with self._opener.open(request, timeout=self.timeout) as response:
                return response.read()
        except urllib.error.HTTPError as exc:
            if exc.code == 404 and missing is not None:
                return missing
            detail = exc.read(300).decode("utf-8", errors="replace").strip().splitlines()
            reason = f"{exc.code} {exc.reason}" + (f": {detail[0]}" if detail else "")
            if exc.code == 400:  # the SPARQL text was refused
                raise KBError("E0814", f"malformed SPARQL: the server answered {reason}", shown(url)) from None
            raise KBError("E0802", f"the knowledge base server answered {reason}", shown(url)) from None
        except (TimeoutError, socket.timeout):
            raise KBError("E0802", f"the knowledge base server did not answer within {self.timeout:g} s "
                          "(--kb-timeout SECONDS)", shown(url)) from None
        except urllib.error.URLError as exc:
            reason = exc.reason
            if isinstance(reason, (TimeoutError, socket.timeout)):
                raise KBError("E0802", f"the knowledge base server did not answer within {self.timeout:g} s "
                              "(--kb-timeout SECONDS)", shown(url)) from None
            text = getattr(reason, "strerror", None) or str(reason)
            raise KBError("E0802", f"cannot reach the knowledge base server: {text}", shown(url)) from None
        except (OSError, ValueError) as exc:  # a connection reset mid-answer, a malformed reply
            raise KBError("E0802", f"the knowledge base server failed: {exc}", shown(url)) from None

    def select(self, query: str) -> list[dict]:
        body = self._request(self.endpoints.query, query.encode("utf-8"), "application/sparql-query",
                             "application/sparql-results+json")
        try:
            solutions = pyoxigraph.parse_query_results(body, format=pyoxigraph.QueryResultsFormat.JSON)
        except (SyntaxError, ValueError, OSError) as exc:
            raise KBError("E0802", f"the knowledge base server's answer is no SPARQL JSON result: {exc}",
                          self.location) from None
        if isinstance(solutions, pyoxigraph.QueryBoolean):
            return [{"result": bool(solutions)}]
        names = [v.value for v in solutions.variables]
        return [{n: python_value(s[n]) for n in names if s[n] is not None} for s in solutions]

    def construct(self, query: str) -> str:
        body = self._request(self.endpoints.query, query.encode("utf-8"), "application/sparql-query",
                             "application/n-triples")
        return body.decode("utf-8")

    def results(self, query: str):
        # One request whatever the query's form: the server answers a SELECT
        # or ASK in the results JSON, a CONSTRUCT or DESCRIBE in N-Triples.
        body = self._request(self.endpoints.query, query.encode("utf-8"), "application/sparql-query",
                             "application/sparql-results+json, application/n-triples;q=0.9")
        try:
            if body.lstrip()[:1] == b"{":
                return pyoxigraph.parse_query_results(body, format=pyoxigraph.QueryResultsFormat.JSON)
            return [q.triple for q in pyoxigraph.parse(body, format=pyoxigraph.RdfFormat.N_TRIPLES)]
        except (SyntaxError, ValueError, OSError) as exc:
            raise KBError("E0802", f"the knowledge base server's answer is no SPARQL result: {exc}",
                          self.location) from None

    def apply(self, update: str) -> None:
        self._request(self.endpoints.update, update.encode("utf-8"), "application/sparql-update", "*/*")

    def graph_triples(self, graph: str) -> str:
        """One named graph by the Graph Store HTTP Protocol, as N-Triples."""
        # A graph without triples does not exist for the server: 404, an empty graph.
        body = self._request(f"{self.endpoints.store}?graph={quote(graph, safe='')}", None, None,
                             "application/n-triples", missing=b"")
        return body.decode("utf-8")
