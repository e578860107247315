"""Part-labelled parametric objects and imported user meshes."""

from afforddex_core.data.objects.catalog import build_object, category_names, get_category, sample_object
from afforddex_core.data.objects.instance import ObjectError, ObjectInstance

__all__ = ["ObjectError", "ObjectInstance", "build_object", "category_names", "get_category", "sample_object"]
