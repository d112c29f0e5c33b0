"""The data schema (config/schema.yaml), written once and read by the C++ core (src/core/base/schema.cpp)
and by the Python side: HDF5 table columns (names, dtypes, units, descriptions) and campaign matrices."""
import os

from pcc_lab.paths import package_dir


def schema_path():
    return os.environ.get("PCC_LAB_SCHEMA") or os.path.join(package_dir(), "config", "schema.yaml")


def load_schema(path=None):
    import yaml
    path = path or schema_path()
    with open(path) as f:
        return yaml.safe_load(f)


def table_columns(table, path=None):
    """[(name, dtype, units, description)] of an HDF5 table of the schema."""
    return [(c["name"], c["dtype"], str(c["units"]), c["description"]) for c in load_schema(path)["tables"][table]]


def matrices(path=None):
    """The campaign matrices (table1, table7) as dictionaries."""
    return load_schema(path)["matrices"]
